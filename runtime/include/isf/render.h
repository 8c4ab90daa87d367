/*
 * isf/render.h: the renderers of isf, in C.
 *
 * The progressive refinement renderer of Gamito & Maddock (2005): the view frustum is split into cells
 * (k-d splits along the image-plane u, v and the depth t), a priority queue keeps the cells that may hold
 * the surface in order of their rAA variance <f> (the radius of f over the cell, eq. 3b), depth marching
 * skips the empty cells behind, and after every iteration the image holds the best estimate so far.
 * And a baseline: a ray caster with one ray per pixel centre, its first intersection isolated with the
 * rAA kernel along the ray and refined with the point kernel.  Both fill the same buffers.
 *
 * The renderers call the surface only through the kernels of isf/kernel.h.
 *
 * Threads: one thread steps a renderer (isf_renderer_step, or isf_refiner_start); any other thread may
 * call isf_renderer_snapshot, isf_renderer_stats and isf_renderer_cancel at any time: a snapshot always
 * shows the buffers as they were between two steps.  isf_display_start runs such a reader at a fixed
 * rate (the two-thread model of the paper, section 2.5).  Within a step, isf_render_options.threads
 * refiners work on as many threads (the stepping one and others started for the step, joined before
 * it returns); the finished image is the same for any number.
 */
#ifndef ISF_RENDER_H
#define ISF_RENDER_H

#include "isf/isf.h"
#include "isf/kernel.h"

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The largest image: width * height (the buffers are 4 bytes a pixel, the snapshot more). */
#define ISF_MAX_PIXELS (1L << 25)
#define ISF_MAX_SIDE 16384

typedef struct isf_view {
    double eye[3], target[3], up[3];
    double fov_deg; /* vertical field of view, 0 < fov < 180 */
    int width, height;
} isf_view;

typedef struct isf_shading {
    double light_dir[3]; /* towards the light; need not be unit */
    double light_color[3];
    double albedo[3];
    double background[3];
    double ambient, specular, shininess;
} isf_shading;

/* kind: ISF_BOUNDS_* (isf/isf.h) */
typedef struct isf_bounds {
    int kind;
    double center[3], radius; /* sphere */
    double min[3], max[3];    /* box */
} isf_bounds;

/* The camera of section 2.2, in unit pixels: a point of the frustum is o + t * (u*pu + v*pv + pt),
 * where pixel (i, j) has its centre at (u, v) = (i + 1/2, j + 1/2), j = 0 being the top row, and t is
 * the depth along the view direction (world units).  pu and pv are a pixel's width and height at
 * depth 1; pt goes from the eye to the image's top-left corner at depth 1. */
typedef struct isf_camera {
    double o[3], pu[3], pv[3], pt[3];
    double forward[3]; /* unit view direction */
    int width, height;
    int up_replaced; /* 1 when the given up was parallel to the view and another was chosen */
} isf_camera;

/* Builds the camera; returns 0, or -1 for an invalid view (message in err). */
int isf_camera_make(const isf_view *view, isf_camera *cam, char *err, size_t errlen);

/* The rAA coordinates (eq. 7 and 8) of the cell [ua, ub] x [va, vb] x [ta, tb], enclosing the cell
 * under floating-point rounding too. */
void isf_cell_coords(const isf_camera *cam, double ua, double ub, double va, double vb, double ta, double tb,
                     isf_raa xyz[3]);
/* The same for n <= ISF_LANES cells at once, lane j's box box[0..5][j] (ua, ub, va, vb, ta, tb): lane j
 * of xyz[i] is isf_cell_coords' xyz[i] for that box, bit for bit (runtime/raa_lanes.c). */
void isf_raa_cell_coords_n(int n, const isf_camera *cam, const double (*box)[ISF_LANES], isf_raa_lanes xyz[3]);

/* The methods (ISF_METHOD_*) and isf_render_options are in isf/isf.h.  The reference: per pixel the
 * first root along the ray through its centre, isolated with the rAA kernel down to 2^-16 pixel
 * footprints and refined to near machine precision, never stopping early at an interval whose ends
 * have the same sign; optionally supersampled. */
#define ISF_MAX_SAMPLES 16
#define ISF_MAX_THREADS 64 /* isf_render_options.threads at most */
#define ISF_DEFAULT_QUEUE_BYTES (1ull << 30) /* 1 GiB: 26.8 million cells */

typedef struct isf_kernels {
    isf_point_fn point;   /* value and gradient: shading, and the ray caster's root refinement */
    isf_raa_fn raa;       /* range over a cell; may be NULL where the specialised kernels are given:
                             the plain ranges (isf_render_options.no_prune, the first look along the
                             view) are then raa_spec's under the root specialisation, the same doubles */
    const double *params; /* copied by isf_renderer_create */
    int nparams;
    isf_value_fn value;   /* optional (NULL: the point kernel's value): root refinement */
    /* Optional, together (NULL: no pruning): the specialised kernels and the graph's choices
     * (isf/kernel.h); the renderer copies prune. */
    isf_point_spec_fn point_spec;
    isf_raa_spec_fn raa_spec;
    isf_value_spec_fn value_spec;
    const isf_prune_info *prune;
    /* Optional (NULL: one cell a call): the rAA kernel over batches of cells (isf/kernel.h); the
     * progressive renderer then tests the children of several cells in one call.  The same images. */
    isf_raa_batch_fn raa_batch;
    isf_raa_batch_spec_fn raa_batch_spec; /* optional, with the specialised kernels (raa_batch may then
                                             be NULL: unspecialised cells are tested a cell a call) */
    /* A level of detail (isf_render_options.lod): nonzero when the kernels read its 4 params at
     * params[lod_index] to params[lod_index + 3] (isfc puts them after the surface's own); the renderer
     * sets them from the camera and the option, in its copy of the params. */
    int lod;
    int lod_index;
    /* Optional (NULL: a point a call): the batched point and value kernels (isf/kernel.h), and their
     * specialised forms (with the specialised kernels); band leaves then take ISF_POINT_LANES pixels
     * at a time.  The same images. */
    isf_point_batch_fn point_batch;
    isf_value_batch_fn value_batch;
    isf_point_batch_spec_fn point_batch_spec;
    isf_value_batch_spec_fn value_batch_spec;
} isf_kernels;

/* isf_stats: isf/isf.h */

/* The deepest level of the t-tree of cells: t = t_near + i h, h = (t_far - t_near) / 2^L, stays exact. */
#define ISF_MAX_T_LEVEL 52


/* Creates a renderer; returns NULL with a message in err on invalid input (never aborts). */
isf_renderer *isf_renderer_create(const isf_view *view, const isf_shading *shading, const isf_bounds *bounds,
                                  const isf_kernels *surface, const isf_render_options *options, char *err,
                                  size_t errlen);
void isf_renderer_destroy(isf_renderer *r); /* NULL is fine */

/* Runs until max_iterations more iterations (0: no limit) or max_seconds (<= 0: no limit) have passed,
 * the image is complete, or it is cancelled.  Returns 1 when complete, 0 otherwise. */
int isf_renderer_step(isf_renderer *r, uint64_t max_iterations, double max_seconds);
/* Makes the running step (and every later one) return soon; thread-safe. */
void isf_renderer_cancel(isf_renderer *r);
/* isf_renderer_stats: isf/isf.h (returns ISF_ERROR_ARGUMENT for a NULL r or s) */
const isf_camera *isf_renderer_camera(const isf_renderer *r);

/* The top-of-queue variance recorded every variance_every iterations: *n values; pointer valid until
 * the next step. */
const float *isf_renderer_variance_curve(isf_renderer *r, size_t *n);

/* A snapshot of the buffers, resolved per pixel (row-major, row 0 at the top).  Every array is the
 * caller's, width*height (rgb and normal: 3 floats a pixel) or NULL to skip it.  The progressive
 * renderer first renders the queued cells no snapshot has shown yet (a point evaluation each, counted
 * in the stats: a render that takes snapshots makes more point evaluations and records than one that
 * does not, the same images).
 *   rgb:      the shaded image (linear, 0..1)
 *   depth:    Euclidean distance from the eye to the centre of the cell that last wrote the pixel
 *             (the ray caster: to the hit); +inf for background
 *   normal:   unit normal there (the gradient's direction); 0 for background
 *   variance: <f> of that cell; 0 for background
 *   coverage: 1 where a cell that may hold the surface covers the pixel, else 0 */
/* (isf_image: isf/isf.h) */
void isf_renderer_snapshot(isf_renderer *r, const isf_image *out);

/* The reference's first intersection along the ray through the image point (u, v) (pixel (i, j) has
 * its centre at (i + 1/2, j + 1/2)): returns 1 on a hit, with the Euclidean distance from the eye and
 * the point (either may be NULL), else 0.  Thread-safe (it waits for a running step). */
int isf_renderer_pick(isf_renderer *r, double u, double v, double *distance, double point[3]);

/* ---- the two-thread model ---- */

/* A refiner thread: steps r until it is complete or cancelled. */
typedef struct isf_refiner isf_refiner;
isf_refiner *isf_refiner_start(isf_renderer *r);
/* Waits for the refiner to finish (after isf_renderer_cancel, soon). */
void isf_refiner_join(isf_refiner *t);

/* A display thread: every 1/hz seconds takes a snapshot of r into the buffers of out and calls
 * frame(user, stats); sleeps in between, so that the refiner has the CPU. */
typedef struct isf_display isf_display;
typedef void (*isf_frame_fn)(void *user, const isf_image *image, const isf_stats *stats);
isf_display *isf_display_start(isf_renderer *r, double hz, const isf_image *out, isf_frame_fn frame, void *user);
void isf_display_stop(isf_display *d); /* stops and joins; NULL is fine */

#ifdef __cplusplus
}
#endif
#endif
