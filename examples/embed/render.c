/*
 * render: draws a surface written in the isf language, compiled at run time by libisf (LLVM's JIT).
 *
 *   render SURFACE.isf OUT.png [WIDTHxHEIGHT] [NAME=VALUE]...
 *
 * It compiles the file (printing its errors as a compiler does, if it has any), lists the surface's
 * params and sets those given as NAME=VALUE, sets the image size (320x240 unless given), renders
 * progressively until the image is complete, printing the progress every quarter of a second, and
 * writes the shaded image (.png, .ppm or .pfm).  render_aot.c does the same with a surface compiled
 * ahead of time, without LLVM.  README.md says how to build both.
 */
#include <isf/isf.h>

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Prints what failed, the status and the handle's message; returns the exit status 1. */
static int fail(const char *what, isf_status status, const char *message) {
    fprintf(stderr, "render: %s: %s%s%s\n", what, isf_status_string(status), *message ? ": " : "", message);
    return 1;
}

/* The params, their values, and the image size: the command line's WIDTHxHEIGHT and NAME=VALUE. */
static int configure(isf_surface *s, int argc, char **argv) {
    int width = 320, height = 240;
    for (int i = 0; i < argc; i++) {
        const char *eq = strchr(argv[i], '=');
        if (!eq) {
            char end;
            if (sscanf(argv[i], "%dx%d%c", &width, &height, &end) != 2) {
                fprintf(stderr, "render: '%s' is neither WIDTHxHEIGHT nor NAME=VALUE\n", argv[i]);
                return 1;
            }
            continue;
        }
        char name[64];
        char *end;
        double value = strtod(eq + 1, &end);
        if ((size_t)(eq - argv[i]) >= sizeof name || end == eq + 1 || *end) {
            fprintf(stderr, "render: '%s' is not NAME=VALUE\n", argv[i]);
            return 1;
        }
        memcpy(name, argv[i], (size_t)(eq - argv[i]));
        name[eq - argv[i]] = 0;
        isf_status st = isf_surface_set_param(s, name, value);
        if (st != ISF_OK) return fail("cannot set a param", st, isf_surface_error(s));
    }

    int n = isf_surface_param_count(s);
    printf("%d param%s\n", n, n == 1 ? "" : "s");
    for (int i = 0; i < n; i++) {
        const char *name = isf_surface_param_name(s, i);
        double value;
        isf_status st = isf_surface_get_param(s, name, &value);
        if (st != ISF_OK) return fail("cannot read a param", st, isf_surface_error(s));
        printf("  %s = %g\n", name, value);
    }

    isf_status st = isf_surface_set_image_size(s, width, height);
    if (st != ISF_OK) return fail("cannot set the image size", st, isf_surface_error(s));
    return 0;
}

/* Renders s until the image is complete, and writes it to path. */
static int render(isf_surface *s, const char *path) {
    isf_render_options options;
    isf_render_options_default(&options); /* the progressive renderer, as isfc render does */
    isf_renderer *r = NULL;
    isf_status st = isf_renderer_new(s, &options, &r);
    if (st != ISF_OK) return fail("cannot render", st, isf_surface_error(s));

    isf_stats stats;
    int done = 0;
    while (!done) {
        /* a quarter of a second of refinement; another thread could read the image meanwhile */
        st = isf_renderer_run(r, 0, 0.25, &done);
        if (st == ISF_OK) st = isf_renderer_stats(r, &stats);
        if (st != ISF_OK) {
            int rc = fail("rendering failed", st, isf_renderer_error(r));
            isf_renderer_destroy(r);
            return rc;
        }
        printf("  %6.2f s  %9" PRIu64 " iterations  %7" PRIu64 " leaves%s\n", stats.seconds, stats.iterations,
               stats.leaves, done ? "  done" : "");
    }

    st = isf_renderer_write_image(r, path, ISF_BUFFER_SHADE);
    if (st != ISF_OK) {
        int rc = fail("cannot write the image", st, isf_renderer_error(r));
        isf_renderer_destroy(r);
        return rc;
    }
    printf("wrote %s (%d x %d)\n", path, stats.width, stats.height);
    isf_renderer_destroy(r);
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: render SURFACE.isf OUT.png [WIDTHxHEIGHT] [NAME=VALUE]...\n");
        return 2;
    }
    printf("isf %s\n", isf_version());

    /* On failure the handle still holds the message: for errors in the file, the diagnostics
     * formatted as "file:line:col: error: ...", each with its line and a caret under the column. */
    isf_surface *s = NULL;
    isf_status st = isf_surface_compile_file(argv[1], &s);
    if (st != ISF_OK) {
        const char *message = isf_surface_error(s);
        size_t len = strlen(message);
        fprintf(stderr, "%s%s", message, len && message[len - 1] == '\n' ? "" : "\n");
        fprintf(stderr, "render: cannot compile %s: %s\n", argv[1], isf_status_string(st));
        isf_surface_destroy(s);
        return 1;
    }

    int rc = configure(s, argc - 3, argv + 3);
    if (rc == 0) rc = render(s, argv[2]);
    isf_surface_destroy(s);
    return rc;
}
