/*
 * The C API of isf/isf.h, the part in libisf_runtime: surfaces (from ahead-of-time descriptors, or made
 * by libisf's JIT through isf_surface_make), their params and scenes, and renderers over the renderer
 * of render.c.  No LLVM here.
 *
 * A surface is reference-counted: its handle holds one reference and every renderer made from it one
 * more, so that the kernels (the JIT's code) outlive every renderer that calls them, whatever order the
 * program destroys things in.
 */
#define _POSIX_C_SOURCE 200809L
#include "isf_api_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

struct isf_surface {
    atomic_int refs;
    int ok; /* compiled (else: only the diagnostics) */
    isf_point_fn point;
    isf_raa_fn raa;
    isf_value_fn value;
    /* pruning (NULL: none); the owner keeps prune's arrays */
    isf_point_spec_fn point_spec;
    isf_raa_spec_fn raa_spec;
    isf_value_spec_fn value_spec;
    const isf_prune_info *prune;
    isf_raa_batch_fn raa_batch; /* NULL: none */
    isf_raa_batch_spec_fn raa_batch_spec;
    isf_point_batch_fn point_batch; /* NULL: none */
    isf_value_batch_fn value_batch;
    isf_point_batch_spec_fn point_batch_spec;
    isf_value_batch_spec_fn value_batch_spec;
    int lod; /* the kernels read a level of detail's 4 params after the nparams (isf_kernels.lod) */
    int nparams;
    char **names;
    double *values; /* nparams + 1 (a trailing 0: never an empty array) */
    isf_scene scene;
    void (*release)(void *owner);
    void *owner;
    /* the last failure, and the errors of a failed compile */
    char *message;
    size_t ndiag;
    int *lines, *columns;
    char **diags;
};

const char *isf_version(void) { return ISF_VERSION_STRING; }

const char *isf_status_string(isf_status s) {
    switch (s) {
    case ISF_OK: return "ok";
    case ISF_ERROR_ARGUMENT: return "invalid argument";
    case ISF_ERROR_COMPILE: return "the source has errors";
    case ISF_ERROR_NOT_FOUND: return "not found";
    case ISF_ERROR_IO: return "input/output error";
    case ISF_ERROR_MEMORY: return "out of memory";
    case ISF_ERROR_UNSUPPORTED: return "unsupported";
    case ISF_ERROR_STATE: return "not possible in this state";
    }
    return "unknown status";
}

static char *dup(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

isf_status isf__surface_fail(isf_surface *s, isf_status status, const char *fmt, ...) {
    if (!s) return status;
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    char *m = dup(buf);
    if (m) {
        free(s->message);
        s->message = m;
    }
    return status;
}

void isf_scene_default(isf_scene *sc) {
    static const isf_scene d = {
        {0, 0, -4}, {0, 0, 0}, {0, 1, 0}, 40,
        {0.5, 0.7, -0.6}, {1, 1, 1}, {0.85, 0.8, 0.75}, 0.12, 0.0, 32,
        800, 600, {0, 0, 0},
        ISF_BOUNDS_NONE, {0, 0, 0}, 0, {0, 0, 0}, {0, 0, 0},
    };
    *sc = d;
}

static int finite3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }
static int nonneg3(const double v[3]) { return v[0] >= 0 && v[1] >= 0 && v[2] >= 0; }
static int zero3(const double v[3]) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }

static const char *scene_problem(const isf_scene *sc) {
    if (!finite3(sc->eye) || !finite3(sc->target) || !finite3(sc->up) || !isfinite(sc->fov_deg))
        return "the camera's values must be finite";
    if (sc->eye[0] == sc->target[0] && sc->eye[1] == sc->target[1] && sc->eye[2] == sc->target[2])
        return "the camera's eye and target must differ";
    if (zero3(sc->up)) return "the camera's up must not be the zero vector";
    if (!(sc->fov_deg > 0 && sc->fov_deg < 180)) return "the field of view must be between 0 and 180 degrees";
    if (!finite3(sc->light_direction) || zero3(sc->light_direction)) return "the light's direction must be finite and not zero";
    if (!finite3(sc->light_color) || !nonneg3(sc->light_color)) return "the light's colour must be finite and not negative";
    if (!finite3(sc->albedo) || !nonneg3(sc->albedo)) return "the albedo must be finite and not negative";
    if (!(sc->ambient >= 0) || !isfinite(sc->ambient)) return "the ambient term must be finite and not negative";
    if (!(sc->specular >= 0) || !isfinite(sc->specular)) return "the specular term must be finite and not negative";
    if (!(sc->shininess > 0) || !isfinite(sc->shininess)) return "the shininess must be finite and positive";
    if (sc->width < 1 || sc->height < 1 || sc->width > ISF_MAX_SIDE || sc->height > ISF_MAX_SIDE ||
        (long)sc->width * sc->height > ISF_MAX_PIXELS)
        return "size"; /* (formatted by isf_scene_check, as the renderer says it) */
    if (!finite3(sc->background) || !nonneg3(sc->background)) return "the background must be finite and not negative";
    if (sc->bounds == ISF_BOUNDS_SPHERE) {
        if (!finite3(sc->bounds_center) || !(sc->bounds_radius > 0) || !isfinite(sc->bounds_radius))
            return "a bounding sphere needs a finite centre and a positive radius";
    } else if (sc->bounds == ISF_BOUNDS_BOX) {
        if (!finite3(sc->bounds_min) || !finite3(sc->bounds_max)) return "a bounding box needs finite corners";
        for (int i = 0; i < 3; i++)
            if (!(sc->bounds_min[i] < sc->bounds_max[i])) return "a bounding box needs min below max in every coordinate";
    } else if (sc->bounds != ISF_BOUNDS_NONE) {
        return "the bounds are ISF_BOUNDS_NONE, ISF_BOUNDS_SPHERE or ISF_BOUNDS_BOX";
    }
    return "";
}

int isf_scene_check(const isf_scene *sc, char *why, size_t n) {
    const char *p = scene_problem(sc);
    if (!*p) return 0;
    if (!strcmp(p, "size"))
        snprintf(why, n, "an image of %d x %d pixels is not supported (each side 1 to %d, at most %ld pixels)", sc->width,
                 sc->height, ISF_MAX_SIDE, (long)ISF_MAX_PIXELS);
    else
        snprintf(why, n, "%s", p);
    return -1;
}

static void surface_free(isf_surface *s) {
    if (s->release) s->release(s->owner);
    for (int i = 0; i < s->nparams; i++) free(s->names[i]);
    free(s->names);
    free(s->values);
    free(s->message);
    for (size_t i = 0; i < s->ndiag; i++) free(s->diags[i]);
    free(s->diags);
    free(s->lines);
    free(s->columns);
    free(s);
}

static void surface_unref(isf_surface *s) {
    if (s && atomic_fetch_sub(&s->refs, 1) == 1) surface_free(s);
}

isf_surface *isf_surface_make(const char *name, isf_point_fn point, isf_raa_fn raa, isf_value_fn value, int nparams,
                              const char *const *names, const double *defaults, const isf_scene *scene,
                              void (*release)(void *owner), void *owner) {
    (void)name;
    isf_surface *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    atomic_init(&s->refs, 1);
    s->ok = 1;
    s->point = point, s->raa = raa, s->value = value;
    s->names = calloc((size_t)nparams + 1, sizeof *s->names);
    s->values = calloc((size_t)nparams + 1, sizeof *s->values);
    if (!s->names || !s->values) {
        surface_free(s);
        return NULL;
    }
    for (int i = 0; i < nparams; i++) {
        s->names[i] = dup(names[i]);
        if (!s->names[i]) {
            s->nparams = i;
            surface_free(s);
            return NULL;
        }
        s->values[i] = defaults[i];
    }
    s->nparams = nparams;
    s->scene = *scene;
    s->release = release, s->owner = owner; /* (set last: a failure above must not release the caller's code) */
    return s;
}

isf_surface *isf_surface_make_failed(const char *message, size_t ndiag, const int *lines, const int *columns,
                                     const char *const *messages) {
    isf_surface *s = calloc(1, sizeof *s);
    if (!s) return NULL;
    atomic_init(&s->refs, 1);
    isf_scene_default(&s->scene);
    s->message = dup(message ? message : "");
    s->lines = calloc(ndiag + 1, sizeof *s->lines);
    s->columns = calloc(ndiag + 1, sizeof *s->columns);
    s->diags = calloc(ndiag + 1, sizeof *s->diags);
    if (!s->message || !s->lines || !s->columns || !s->diags) {
        surface_free(s);
        return NULL;
    }
    for (size_t i = 0; i < ndiag; i++) {
        s->diags[i] = dup(messages[i]);
        if (!s->diags[i]) break;
        s->lines[i] = lines[i], s->columns[i] = columns[i];
        s->ndiag = i + 1;
    }
    return s;
}

isf_status isf_surface_from_aot(const isf_aot_surface *d, isf_surface **out) {
    if (!out) return ISF_ERROR_ARGUMENT;
    *out = NULL;
    if (!d) return ISF_ERROR_ARGUMENT;
    int spec = d->prune && d->point_spec && d->raa_spec && d->value_spec;
    if (d->abi != ISF_AOT_ABI || !d->point || (!d->raa && !spec) || !d->value ||
        (d->nparams && (!d->param_names || !d->param_defaults)))
        return ISF_ERROR_UNSUPPORTED;
    /* (the kernel pointers are data pointers in the descriptor: converted back as they were made) */
    isf_point_fn point;
    isf_raa_fn raa;
    isf_value_fn value;
    memcpy(&point, &d->point, sizeof point);
    memcpy(&raa, &d->raa, sizeof raa);
    memcpy(&value, &d->value, sizeof value);
    *out = isf_surface_make(d->name, point, raa, value, (int)d->nparams, d->param_names, d->param_defaults, &d->scene, NULL, NULL);
    if (!*out) return ISF_ERROR_MEMORY;
    if (spec) {
        isf_point_spec_fn ps;
        isf_raa_spec_fn rs;
        isf_value_spec_fn vs;
        memcpy(&ps, &d->point_spec, sizeof ps);
        memcpy(&rs, &d->raa_spec, sizeof rs);
        memcpy(&vs, &d->value_spec, sizeof vs);
        isf__surface_set_prune(*out, ps, rs, vs, d->prune);
    }
    if (d->raa_batch || (spec && d->raa_batch_spec)) {
        isf_raa_batch_fn rb = NULL;
        isf_raa_batch_spec_fn rbs = NULL;
        if (d->raa_batch) memcpy(&rb, &d->raa_batch, sizeof rb);
        if (d->raa_batch_spec) memcpy(&rbs, &d->raa_batch_spec, sizeof rbs);
        isf__surface_set_batch(*out, rb, rbs);
    }
    if (d->point_batch && d->value_batch) {
        isf_point_batch_fn pb;
        isf_value_batch_fn vb;
        isf_point_batch_spec_fn pbs = NULL;
        isf_value_batch_spec_fn vbs = NULL;
        memcpy(&pb, &d->point_batch, sizeof pb);
        memcpy(&vb, &d->value_batch, sizeof vb);
        if (d->point_batch_spec && d->value_batch_spec) {
            memcpy(&pbs, &d->point_batch_spec, sizeof pbs);
            memcpy(&vbs, &d->value_batch_spec, sizeof vbs);
        }
        isf__surface_set_points(*out, pb, vb, pbs, vbs);
    }
    isf__surface_set_lod(*out, d->lod != 0);
    return ISF_OK;
}

void isf__surface_set_lod(isf_surface *s, int lod) { s->lod = lod != 0; }
void isf__surface_set_batch(isf_surface *s, isf_raa_batch_fn raa_batch, isf_raa_batch_spec_fn raa_batch_spec) {
    s->raa_batch = raa_batch, s->raa_batch_spec = raa_batch_spec;
}
void isf__surface_set_points(isf_surface *s, isf_point_batch_fn point_batch, isf_value_batch_fn value_batch,
                             isf_point_batch_spec_fn point_batch_spec, isf_value_batch_spec_fn value_batch_spec) {
    s->point_batch = point_batch, s->value_batch = value_batch;
    s->point_batch_spec = point_batch_spec, s->value_batch_spec = value_batch_spec;
}
void isf__surface_set_prune(isf_surface *s, isf_point_spec_fn point_spec, isf_raa_spec_fn raa_spec,
                            isf_value_spec_fn value_spec, const isf_prune_info *prune) {
    s->point_spec = point_spec, s->raa_spec = raa_spec, s->value_spec = value_spec, s->prune = prune;
}

void isf_surface_destroy(isf_surface *s) { surface_unref(s); }

const char *isf_surface_error(const isf_surface *s) { return s && s->message ? s->message : ""; }

size_t isf_surface_diagnostic_count(const isf_surface *s) { return s ? s->ndiag : 0; }

isf_status isf_surface_diagnostic(const isf_surface *s, size_t i, int *line, int *column, const char **message) {
    if (!s || i >= s->ndiag) return ISF_ERROR_ARGUMENT;
    if (line) *line = s->lines[i];
    if (column) *column = s->columns[i];
    if (message) *message = s->diags[i];
    return ISF_OK;
}

int isf_surface_param_count(const isf_surface *s) { return s ? s->nparams : 0; }

const char *isf_surface_param_name(const isf_surface *s, int i) {
    return s && i >= 0 && i < s->nparams ? s->names[i] : NULL;
}

static int param_index(const isf_surface *s, const char *name) {
    for (int i = 0; i < s->nparams; i++)
        if (!strcmp(s->names[i], name)) return i;
    return -1;
}

isf_status isf_surface_get_param(const isf_surface *s, const char *name, double *value) {
    if (!s || !name || !value) return ISF_ERROR_ARGUMENT;
    int i = param_index(s, name);
    if (i < 0) return isf__surface_fail((isf_surface *)s, ISF_ERROR_NOT_FOUND, "the surface has no param '%s'", name);
    *value = s->values[i];
    return ISF_OK;
}

isf_status isf_surface_set_param(isf_surface *s, const char *name, double value) {
    if (!s) return ISF_ERROR_ARGUMENT;
    if (!name) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "isf_surface_set_param: the name is NULL");
    int i = param_index(s, name);
    if (i < 0) return isf__surface_fail(s, ISF_ERROR_NOT_FOUND, "the surface has no param '%s'", name);
    if (!isfinite(value)) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "param '%s': the value must be finite", name);
    s->values[i] = value;
    return ISF_OK;
}

isf_status isf_surface_get_scene(const isf_surface *s, isf_scene *out) {
    if (!s || !out) return ISF_ERROR_ARGUMENT;
    *out = s->scene;
    return ISF_OK;
}

isf_status isf_surface_set_scene(isf_surface *s, const isf_scene *scene) {
    if (!s) return ISF_ERROR_ARGUMENT;
    if (!scene) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "isf_surface_set_scene: the scene is NULL");
    char why[256];
    if (isf_scene_check(scene, why, sizeof why)) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "%s", why);
    s->scene = *scene;
    return ISF_OK;
}

isf_status isf_surface_set_camera(isf_surface *s, const double eye[3], const double target[3], const double up[3],
                                  double fov_deg) {
    if (!s) return ISF_ERROR_ARGUMENT;
    if (!eye || !target || !up) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "isf_surface_set_camera: a vector is NULL");
    isf_scene sc = s->scene;
    memcpy(sc.eye, eye, sizeof sc.eye);
    memcpy(sc.target, target, sizeof sc.target);
    memcpy(sc.up, up, sizeof sc.up);
    sc.fov_deg = fov_deg;
    return isf_surface_set_scene(s, &sc);
}

isf_status isf_surface_set_light(isf_surface *s, const double direction[3], const double color[3], double ambient) {
    if (!s) return ISF_ERROR_ARGUMENT;
    if (!direction || !color) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "isf_surface_set_light: a vector is NULL");
    isf_scene sc = s->scene;
    memcpy(sc.light_direction, direction, sizeof sc.light_direction);
    memcpy(sc.light_color, color, sizeof sc.light_color);
    sc.ambient = ambient;
    return isf_surface_set_scene(s, &sc);
}

isf_status isf_surface_set_image_size(isf_surface *s, int width, int height) {
    if (!s) return ISF_ERROR_ARGUMENT;
    isf_scene sc = s->scene;
    sc.width = width, sc.height = height;
    return isf_surface_set_scene(s, &sc);
}

/* ---- renderers ---- */

static void renderer_releases_surface(void *s) { surface_unref(s); }

isf_status isf_renderer_new(isf_surface *s, const isf_render_options *options, isf_renderer **out) {
    if (!out) return s ? isf__surface_fail(s, ISF_ERROR_ARGUMENT, "isf_renderer_new: out is NULL") : ISF_ERROR_ARGUMENT;
    *out = NULL;
    if (!s) return ISF_ERROR_ARGUMENT;
    if (!s->ok) return isf__surface_fail(s, ISF_ERROR_STATE, "the surface did not compile: it renders nothing");
    const isf_scene *sc = &s->scene;
    char why[256];
    if (isf_scene_check(sc, why, sizeof why)) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "cannot render: %s", why);
    isf_view view;
    memcpy(view.eye, sc->eye, sizeof view.eye);
    memcpy(view.target, sc->target, sizeof view.target);
    memcpy(view.up, sc->up, sizeof view.up);
    view.fov_deg = sc->fov_deg, view.width = sc->width, view.height = sc->height;
    isf_shading sh;
    memcpy(sh.light_dir, sc->light_direction, sizeof sh.light_dir);
    memcpy(sh.light_color, sc->light_color, sizeof sh.light_color);
    memcpy(sh.albedo, sc->albedo, sizeof sh.albedo);
    memcpy(sh.background, sc->background, sizeof sh.background);
    sh.ambient = sc->ambient, sh.specular = sc->specular, sh.shininess = sc->shininess;
    isf_bounds b;
    memset(&b, 0, sizeof b);
    b.kind = sc->bounds;
    memcpy(b.center, sc->bounds_center, sizeof b.center);
    b.radius = sc->bounds_radius;
    memcpy(b.min, sc->bounds_min, sizeof b.min);
    memcpy(b.max, sc->bounds_max, sizeof b.max);
    isf_render_options o;
    if (options) o = *options;
    else isf_render_options_default(&o);
    /* the params with a trailing 0, as isfc passes them */
    isf_kernels k = {s->point,      s->raa,      s->values,     s->nparams + 1, s->value,
                     s->point_spec, s->raa_spec, s->value_spec, s->prune,        s->raa_batch, s->raa_batch_spec,
                     s->lod,        s->nparams,  s->point_batch, s->value_batch, s->point_batch_spec,
                     s->value_batch_spec};
    char err[256];
    isf_renderer *r = isf_renderer_create(&view, &sh, &b, &k, &o, err, sizeof err);
    if (!r) return isf__surface_fail(s, ISF_ERROR_ARGUMENT, "cannot render: %s", err);
    atomic_fetch_add(&s->refs, 1);
    isf__renderer_on_destroy(r, renderer_releases_surface, s);
    *out = r;
    return ISF_OK;
}

isf_status isf_renderer_run(isf_renderer *r, uint64_t max_iterations, double max_seconds, int *done) {
    if (!r) return ISF_ERROR_ARGUMENT;
    int d = isf_renderer_step(r, max_iterations, max_seconds);
    if (done) *done = d;
    return ISF_OK;
}

isf_status isf_renderer_read(isf_renderer *r, const isf_image *out) {
    if (!r || !out) return ISF_ERROR_ARGUMENT;
    isf_renderer_snapshot(r, out);
    return ISF_OK;
}

static isf_status renderer_fail(isf_renderer *r, isf_status st, const char *fmt, ...) {
    char *m = isf__renderer_message(r);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(m, ISF_RENDERER_MESSAGE_SIZE, fmt, ap);
    va_end(ap);
    return st;
}

isf_status isf_renderer_write_image(isf_renderer *r, const char *path, int buffer) {
    if (!r) return ISF_ERROR_ARGUMENT;
    if (!path) return renderer_fail(r, ISF_ERROR_ARGUMENT, "isf_renderer_write_image: the path is NULL");
    if (buffer < ISF_BUFFER_SHADE || buffer > ISF_BUFFER_COVERAGE)
        return renderer_fail(r, ISF_ERROR_ARGUMENT, "isf_renderer_write_image: no buffer %d (ISF_BUFFER_*)", buffer);
    const isf_camera *cam = isf_renderer_camera(r);
    size_t n = (size_t)cam->width * cam->height;
    int three = buffer == ISF_BUFFER_SHADE || buffer == ISF_BUFFER_NORMAL;
    float *src = malloc(sizeof(float) * n * (three ? 3 : 1)), *cov = malloc(sizeof(float) * n), *disp = malloc(sizeof(float) * n * 3);
    if (!src || !cov || !disp) {
        free(src), free(cov), free(disp);
        return renderer_fail(r, ISF_ERROR_MEMORY, "out of memory");
    }
    isf_image img = {NULL, NULL, NULL, NULL, cov};
    if (buffer == ISF_BUFFER_SHADE) img.rgb = src;
    else if (buffer == ISF_BUFFER_DEPTH) img.depth = src;
    else if (buffer == ISF_BUFFER_NORMAL) img.normal = src;
    else if (buffer == ISF_BUFFER_VARIANCE) img.variance = src;
    isf_renderer_snapshot(r, &img);
    if (buffer == ISF_BUFFER_COVERAGE) memcpy(src, cov, sizeof(float) * n);
    const char *ext = strrchr(path, '.');
    int floats = ext && !strcasecmp(ext, ".pfm"); /* a float format keeps the values as they are */
    int channels = three ? 3 : 1;
    const float *data = src;
    if (!floats) {
        isf_buffer_display(buffer, n, src, cov, disp, &channels);
        data = disp;
    }
    char err[512];
    int rc = isf_write_image_file(path, cam->width, cam->height, channels, data, err, sizeof err);
    free(src), free(cov), free(disp);
    if (rc == -2) return renderer_fail(r, ISF_ERROR_UNSUPPORTED, "%s", err);
    if (rc != 0) return renderer_fail(r, ISF_ERROR_IO, "%s", err);
    return ISF_OK;
}

const char *isf_renderer_error(const isf_renderer *r) { return r ? isf__renderer_message((isf_renderer *)r) : ""; }
