/*
 * isf/isf.h: the C API of isf, for programs that embed it.  This header is its own reference.
 *
 * A surface f(x) = 0 is written in the isf language (lang/REFERENCE.md).  An isf_surface holds it
 * compiled: two kernels (f with its gradient, and the range of f over a region in reduced affine
 * arithmetic), the values of its params, and its scene (camera, light, image size, bounds), which the
 * file sets and the program may change.  An isf_renderer renders one surface progressively: every
 * step refines the image, and the buffers can be read (or written to a file) at any time.
 *
 * Two libraries provide it:
 *   libisf_runtime  everything here except the two compile functions; no LLVM.  Kernels come from
 *                   `isfc compile FILE.isf -o surface.o` (ahead of time), through isf_surface_from_aot.
 *   libisf          all of it: libisf_runtime, and isf_surface_compile and isf_surface_compile_file,
 *                   which compile at run time with LLVM's JIT.
 *
 * Conventions:
 *   - Every function that can fail returns an isf_status; ISF_OK (0) is success.  The message of the
 *     last failure is kept by the handle the call was made on: isf_surface_error, isf_renderer_error.
 *     (A failed create puts its message on the surface it was given, or, for the compile functions,
 *     on the surface handle they return even on failure; see isf_surface_compile.)
 *   - No call aborts or exits on bad input: a NULL handle or pointer is ISF_ERROR_ARGUMENT.
 *   - Every create has a destroy, and every destroy accepts NULL.
 *   - Strings returned are owned by the handle and valid until the next call on it, or its destroy.
 *
 * Threads:
 *   - Handles are independent: different surfaces and renderers may be used on different threads at
 *     once.  A surface may be shared by several renderers on several threads, as long as nobody
 *     changes it (set_param, set_scene, ...) while a renderer is being created from it; a renderer
 *     copies what it needs when it is created.
 *   - One thread at a time steps a renderer (isf_renderer_run).  While it does, any other thread may
 *     call isf_renderer_read, isf_renderer_stats and isf_renderer_cancel: a read shows the buffers as
 *     they were between two iterations (a display thread, as in section 2.5 of Gamito & Maddock).
 *     Nothing else may be called on a renderer that another thread is running.
 */
#ifndef ISF_ISF_H
#define ISF_ISF_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- version ---- */

#define ISF_VERSION_MAJOR 0
#define ISF_VERSION_MINOR 1
#define ISF_VERSION_PATCH 0
#define ISF_VERSION_STRING "0.1.0"
/* The library's version, "MAJOR.MINOR.PATCH" (it may differ from the header's, ISF_VERSION_STRING). */
const char *isf_version(void);

/* ---- status ---- */

typedef enum isf_status {
    ISF_OK = 0,
    ISF_ERROR_ARGUMENT = 1,    /* a NULL handle or pointer, or a value out of range (the message says which) */
    ISF_ERROR_COMPILE = 2,     /* the source has errors: isf_surface_error and isf_surface_diagnostic */
    ISF_ERROR_NOT_FOUND = 3,   /* no param of that name */
    ISF_ERROR_IO = 4,          /* a file could not be read or written */
    ISF_ERROR_MEMORY = 5,      /* out of memory */
    ISF_ERROR_UNSUPPORTED = 6, /* an image format this library does not write; an unusable descriptor */
    ISF_ERROR_STATE = 7        /* the handle cannot do this (a surface that failed to compile renders nothing) */
} isf_status;

/* A short English name of the status ("ok", "invalid argument", ...); never NULL. */
const char *isf_status_string(isf_status status);

/* ---- the scene ---- */

enum { ISF_BOUNDS_NONE = 0, ISF_BOUNDS_SPHERE = 1, ISF_BOUNDS_BOX = 2 };

/* What a surface is rendered with.  The .isf file's camera, light, image and bounds blocks set it
 * (REFERENCE, section 6); the defaults are those of a file without them. */
typedef struct isf_scene {
    double eye[3], target[3], up[3]; /* the camera; eye != target, up not 0 */
    double fov_deg;                  /* vertical field of view: 0 < fov < 180 */
    double light_direction[3];       /* towards the light; not 0 */
    double light_color[3];           /* each >= 0 */
    double albedo[3];                /* the surface's colour, each >= 0 */
    double ambient, specular, shininess; /* >= 0, >= 0, > 0 */
    int width, height;               /* the image, 1..16384 pixels each, at most 2^25 pixels */
    double background[3];            /* each >= 0 */
    int bounds;                      /* ISF_BOUNDS_*: a region the surface lies in (optional) */
    double bounds_center[3], bounds_radius; /* sphere: radius > 0 */
    double bounds_min[3], bounds_max[3];    /* box: min < max in each coordinate */
} isf_scene;

/* ---- surfaces ---- */

typedef struct isf_surface isf_surface;

/* Compiles isf source text with the JIT (in libisf only: a program linked with libisf_runtime alone
 * has no such symbol, and gets its kernels from isf_surface_from_aot).
 * name is what the diagnostics call the source (a file name; NULL: "<source>").  *out is set to a
 * handle in every case but an invalid argument: on ISF_ERROR_COMPILE it is a surface that holds only
 * the diagnostics (isf_surface_error, isf_surface_diagnostic) and renders nothing; destroy it. */
isf_status isf_surface_compile(const char *source, const char *name, isf_surface **out);
/* The same, reading the file at path (an ISF_ERROR_IO failure still returns a handle with the message). */
isf_status isf_surface_compile_file(const char *path, isf_surface **out);

/* The descriptor that `isfc compile FILE.isf -o surface.o --name NAME` emits into the object file as
 * the constant `const isf_aot_surface isf_aot_NAME`, beside the kernels: declare it
 * `extern const isf_aot_surface isf_aot_NAME;` and link the object.  Not to be filled in by hand. */
/* 2: the rAA value (isf/raa.h) carries its hull, lo and hi (56 bytes; 40 in 1).
 * 3: the specialised kernels and the graph's choices (pruning, isf/kernel.h) follow the scene.
 * 4: the batched rAA kernels (isf_raa_batch_fn, isf_raa_batch_spec_fn) follow them.
 * 5: isf_raa_batch_spec_fn takes a specialisation per lane (isf_spec_lanes).
 * 6: a graph node has up to 4 arguments (isf_prune_info.args), and lod follows the batched kernels.
 * 7: isf_prune_info.segment_start, and isf_spec.out (the loop forms read the surface there).
 * 8: isf_spec_lanes.segs, nsegs and out (the batched specialised kernel's loop form).
 * 9: the batched point and value kernels (isf_point_batch_fn ...) follow lod. */
#define ISF_AOT_ABI 9
typedef struct isf_aot_surface {
    uint32_t abi;          /* ISF_AOT_ABI */
    uint32_t nparams;
    const char *name;      /* NAME */
    const char *source;    /* the file it was compiled from */
    const void *point;     /* the kernels (isf/kernel.h) */
    const void *raa;       /* (may be NULL with the specialised kernels: isf_kernels.raa) */
    const void *value;
    const char *const *param_names; /* nparams names, then a NULL */
    const double *param_defaults;   /* nparams values, then a 0 (never an empty array) */
    isf_scene scene;       /* the file's scene */
    const void *point_spec; /* the specialised kernels, or NULL (a surface without choices) */
    const void *raa_spec;
    const void *value_spec;
    const struct isf_prune_info *prune; /* the graph's choices (NULL with the kernels; isf/kernel.h) */
    const void *raa_batch;  /* the batched rAA kernel, or NULL (the renderer then tests a cell a call) */
    const void *raa_batch_spec; /* its specialised form, or NULL (with the other specialised kernels;
                                   raa_batch may then be NULL too, as raa) */
    uint32_t lod;           /* 1: the kernels read a level of detail's 4 params after the nparams
                               (isf_kernels.lod); 0: the surface has no fractal sum that takes one */
    const void *point_batch; /* the batched point and value kernels, or NULL (a point a call) */
    const void *value_batch;
    const void *point_batch_spec; /* their specialised forms, or NULL (with the other specialised kernels) */
    const void *value_batch_spec;
} isf_aot_surface;

/* A surface from ahead-of-time kernels (libisf_runtime).  ISF_ERROR_UNSUPPORTED when the descriptor's
 * abi is not ISF_AOT_ABI (an object from another version of isfc) or a kernel is missing.  The scene
 * is taken as the descriptor has it; isf_renderer_new checks it.  (isfc itself renders through this
 * function: it fills a descriptor in memory with its JIT's kernels.) */
isf_status isf_surface_from_aot(const isf_aot_surface *desc, isf_surface **out);

void isf_surface_destroy(isf_surface *s);

/* The message of the last failure on s, or "" (never NULL; "" for a NULL s).  After a failed compile,
 * the diagnostics formatted as a compiler prints them: "name:line:col: error: ..." with the line and a
 * caret under the column. */
const char *isf_surface_error(const isf_surface *s);
/* The errors of a failed compile, one by one (0 for a surface that compiled): line and column
 * (1-based; 0 when the error has no position) and the message.  Any of the out pointers may be NULL. */
size_t isf_surface_diagnostic_count(const isf_surface *s);
isf_status isf_surface_diagnostic(const isf_surface *s, size_t i, int *line, int *column, const char **message);

/* Params: the surface's `param` declarations, in order, with their current values (at first their
 * defaults).  A param changes without recompiling; renderers created afterwards use the new value. */
int isf_surface_param_count(const isf_surface *s);
const char *isf_surface_param_name(const isf_surface *s, int i); /* NULL when i is out of range */
isf_status isf_surface_get_param(const isf_surface *s, const char *name, double *value);
isf_status isf_surface_set_param(isf_surface *s, const char *name, double value); /* value finite */

/* The scene (validated as the file's blocks are: an invalid scene is ISF_ERROR_ARGUMENT and changes
 * nothing).  set_camera, set_light and set_image_size change part of it. */
isf_status isf_surface_get_scene(const isf_surface *s, isf_scene *out);
isf_status isf_surface_set_scene(isf_surface *s, const isf_scene *scene);
isf_status isf_surface_set_camera(isf_surface *s, const double eye[3], const double target[3], const double up[3],
                                  double fov_deg);
isf_status isf_surface_set_light(isf_surface *s, const double direction[3], const double color[3], double ambient);
isf_status isf_surface_set_image_size(isf_surface *s, int width, int height);

/* ---- rendering ---- */

typedef struct isf_renderer isf_renderer;

/* The progressive renderer (the default), the ray caster (one ray per pixel: the baseline) and the
 * reference (the exact first intersection per pixel: ground truth). */
enum { ISF_METHOD_PROGRESSIVE = 0, ISF_METHOD_RAYCAST = 1, ISF_METHOD_REFERENCE = 2 };

/* How to render; isf_render_options_default fills in the defaults (those of `isfc render`), and a
 * NULL options pointer means them.  docs/renderer.md explains each. */
typedef struct isf_render_options {
    int method;           /* ISF_METHOD_* */
    double t_near, t_far; /* depth planes; t_far <= t_near: derived from the bounds or by tests */
    double leaf_depth;    /* progressive: a leaf is at most this many pixel footprints deep (1; 0: the paper's rule) */
    int refine_leaves;    /* progressive: 0 shade leaves at their centre, 1 where the pixel's ray meets
                             the surface, 2 (default) also decide the others by a ray test */
    double ray_tolerance; /* ray caster: roots isolated to this many pixel footprints (1/16) */
    uint64_t variance_every;   /* record the top-of-queue variance every N iterations (0: off) */
    uint64_t max_queue;        /* cells the queue keeps at most (0: 8 a pixel, plus 4096) */
    uint64_t max_queue_bytes;  /* bytes the queue takes at most (0: 1 GiB) */
    uint64_t max_records;      /* shading records before compaction (0: 2 a pixel, at least 131072) */
    int samples;               /* reference: samples x samples rays a pixel in the shaded image (1) */
    int no_prune;              /* evaluate the whole surface everywhere (no specialisation per cell or ray interval) */
    uint64_t max_spec_bytes;   /* memory for specialisations at most (0: 64 MiB), and as much again for the
                                  t-ancestry of the cells that marching uses (docs/renderer.md) */
    int threads;               /* refiners, each on a thread of its own (0: one a core, at most 64); the
                                  finished image is the same for any number (docs/renderer.md, "Threads") */
    int no_batch;              /* test one cell (ray interval) a kernel call even with a batched kernel
                                  (to compare: the finished image and the counters are the same) */
    double lod;                /* a level of detail: the octaves of fractal sums finer than lod pixel
                                  footprints at the point's depth are dropped for their mean (0: off, the
                                  exact surface; docs/renderer.md, "Level of detail") */
    int no_band_leaves;        /* progressive: finish no cell larger than a pixel at once (by default,
                                  with refine_leaves 2 and leaf_depth > 0, a cell whose range shows a
                                  thin sheet across it is finished pixel by pixel, each pixel's root
                                  found in its band; docs/renderer.md, "Band leaves"); to compare */
} isf_render_options;
void isf_render_options_default(isf_render_options *o);

/* Makes a renderer for s with its current params and scene (checked as isf_surface_set_scene checks
 * it).  On failure *out is NULL and the message is on s (isf_surface_error). */
isf_status isf_renderer_new(isf_surface *s, const isf_render_options *options, isf_renderer **out);
void isf_renderer_destroy(isf_renderer *r);

/* Refines: at most max_iterations more iterations (0: no limit) and at most max_seconds (<= 0: no
 * limit), or until the image is complete or the renderer is cancelled.  *done (may be NULL) is 1 when
 * the image is complete. */
isf_status isf_renderer_run(isf_renderer *r, uint64_t max_iterations, double max_seconds, int *done);

/* Makes a running isf_renderer_run return soon, and every later one at once.  Any thread. */
void isf_renderer_cancel(isf_renderer *r);

typedef struct isf_stats {
    int method;
    int done;       /* 1 when the image is complete */
    int cancelled;  /* 1 when cancelled */
    int width, height;
    uint64_t iterations;      /* progressive: cells taken from the queue; ray caster, reference: pixels */
    uint64_t cells_pushed;    /* into the queue */
    uint64_t cells_discarded; /* tested and excluded (0 not in the range) */
    uint64_t leaves;          /* leaf cells rendered */
    uint64_t march_steps;     /* cells tested while marching in depth */
    uint64_t raa_evals, point_evals, value_evals; /* kernel evaluations of each kind */
    uint64_t octaves_evaluated, octaves_skipped;  /* fractal noise octaves in rAA (counters shared by
                                                     all threads) */
    uint64_t peak_queue, peak_queue_bytes;
    uint64_t records;         /* shading records written (32 bytes each) */
    uint64_t records_live;    /* records held now */
    uint64_t compactions;     /* times the records no pixel shows were dropped */
    uint64_t memory_bytes;    /* the renderer's own memory at its peak: pixels, records, queue */
    uint64_t queue_dropped;   /* cells not kept because the queue was full */
    double seconds;           /* spent in steps */
    double t_near, t_far;
    double top_variance;      /* <f> of the cell at the top of the queue now (0 when empty) */
    size_t cell_bytes;        /* sizeof the queue's cell */
    /* Progressive: the deepest cell accepted, as its number of k-d splits from the root, and its
     * t-tree level alone (at most 52). */
    uint32_t max_level, max_t_level;
    uint64_t marches_cut;     /* progressive: depth marches cut at their bound of tests (docs/renderer.md) */
    uint64_t band_leaves;     /* progressive: cells finished pixel by pixel in their band (among leaves) */
    uint64_t band_searches;   /* progressive: pixels of band leaves decided by the ray caster's test */
    uint64_t halves_excluded; /* progressive: halves of a split that their parent's form excludes, not tested */
    /* Pruning (docs/renderer.md): the specialisations made, their memory, the refinements
     * refused because it was full, and the graph nodes computed over all rAA evaluations (divide by
     * raa_evals for the mean; the whole graph's nodes when nothing is pruned). */
    uint64_t specs, spec_bytes, specs_refused, live_nodes;
    uint32_t graph_nodes;     /* nodes of the surface's graph (0 when it has no choice to prune) */
    /* Threads: the refiners, the times one took cells from another's queue and the cells it took
     * (docs/renderer.md, "Threads").  With several, peak_queue is the peak of all the queues together,
     * and specs, spec_bytes and live_nodes depend on who refined what. */
    int threads;
    uint64_t steals, cells_stolen;
    /* The level of detail the surface is rendered with (isf_render_options.lod; 0 where it has none:
     * no fractal sum that takes one, or the option off). */
    double lod;
} isf_stats;

/* The statistics so far (any thread; a NULL r or out: ISF_ERROR_ARGUMENT). */
isf_status isf_renderer_stats(isf_renderer *r, isf_stats *out);

/* The buffers, as the best estimate so far, resolved per pixel (row-major, row 0 at the top).  Each
 * array is the caller's, of width * height elements (rgb and normal: 3 floats a pixel), or NULL to
 * skip it.
 *   rgb:      the shaded image (linear, 0..1)
 *   depth:    distance from the eye to the surface (to the centre of the cell that last wrote the
 *             pixel); +inf for the background
 *   normal:   the unit normal there; 0 for the background
 *   variance: <f> of that cell; 0 for the background
 *   coverage: 1 where a cell that may hold the surface covers the pixel, else 0 */
typedef struct isf_image {
    float *rgb, *depth, *normal, *variance, *coverage;
} isf_image;
isf_status isf_renderer_read(isf_renderer *r, const isf_image *out); /* any thread */

/* The buffer to write. */
enum { ISF_BUFFER_SHADE = 0, ISF_BUFFER_DEPTH = 1, ISF_BUFFER_NORMAL = 2, ISF_BUFFER_VARIANCE = 3, ISF_BUFFER_COVERAGE = 4 };
/* Writes a buffer as an image file, chosen by the extension: .png (8 bits; depth near bright, normal
 * 0.5 + n/2, variance scaled to its largest value), .pfm (floats, as they are) or .ppm/.pgm (8 bits).
 * Written to a temporary file in the same directory and renamed: a failure leaves no file.  Other
 * formats: ISF_ERROR_UNSUPPORTED (isfc writes them through OpenImageIO). */
isf_status isf_renderer_write_image(isf_renderer *r, const char *path, int buffer);

/* The message of the last failure on r, or "" (never NULL). */
const char *isf_renderer_error(const isf_renderer *r);

#ifdef __cplusplus
}
#endif
#endif
