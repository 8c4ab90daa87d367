/*
 * The internals of the C API (isf/isf.h) that the two libraries share: libisf_runtime makes surfaces
 * from ahead-of-time descriptors, libisf's JIT path (compiler/api.cpp) from compiled source.  Not
 * installed.
 */
#ifndef ISF_API_INTERNAL_H
#define ISF_API_INTERNAL_H

#include "isf/isf.h"
#include "isf/render.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A surface that compiled: kernels, params (names copied), scene; release(owner) runs on destroy (the
 * JIT frees the kernels' code there).  NULL when out of memory. */
isf_surface *isf_surface_make(const char *name, isf_point_fn point, isf_raa_fn raa, isf_value_fn value, int nparams,
                              const char *const *names, const double *defaults, const isf_scene *scene,
                              void (*release)(void *owner), void *owner);
/* Its specialised kernels and the graph's choices (pruning): the owner keeps prune's arrays. */
/* The batched rAA kernel of a JIT surface. */
void isf__surface_set_batch(isf_surface *s, isf_raa_batch_fn raa_batch, isf_raa_batch_spec_fn raa_batch_spec);
/* The kernels read a level of detail's 4 params after the surface's own (isf_kernels.lod). */
void isf__surface_set_lod(isf_surface *s, int lod);
/* The batched point and value kernels (NULL: none), and their specialised forms (NULL: none). */
void isf__surface_set_points(isf_surface *s, isf_point_batch_fn point_batch, isf_value_batch_fn value_batch,
                             isf_point_batch_spec_fn point_batch_spec, isf_value_batch_spec_fn value_batch_spec);
void isf__surface_set_prune(isf_surface *s, isf_point_spec_fn point_spec, isf_raa_spec_fn raa_spec,
                            isf_value_spec_fn value_spec, const isf_prune_info *prune);
/* A surface that failed: its message (formatted diagnostics) and its errors one by one. */
isf_surface *isf_surface_make_failed(const char *message, size_t ndiag, const int *lines, const int *columns,
                                     const char *const *messages);
/* Sets the message of s (printf style).  Returns status, for `return isf__fail(s, ISF_ERROR_..., ...)`. */
isf_status isf__surface_fail(isf_surface *s, isf_status status, const char *fmt, ...);
/* The scene of a file without settings blocks (REFERENCE, section 6). */
void isf_scene_default(isf_scene *sc);
/* 0 when sc is valid, else -1 with why not in why. */
int isf_scene_check(const isf_scene *sc, char *why, size_t n);

/* Per renderer (render.c): the C API's message buffer, and a call when the renderer is destroyed. */
#define ISF_RENDERER_MESSAGE_SIZE 512
char *isf__renderer_message(isf_renderer *r);
void isf__renderer_on_destroy(isf_renderer *r, void (*fn)(void *), void *arg);

/* The buffer of a snapshot as 8-bit display values (isf_renderer_write_image's scaling): n pixels of
 * src (depth, variance, coverage: 1 float; rgb, normal: 3), coverage for the background; writes
 * channels (1 or 3) floats a pixel in 0..1 into out. */
void isf_buffer_display(int buffer, size_t n, const float *src, const float *coverage, float *out, int *channels);
/* Image files without OpenImageIO: .png (8 bits, stored), .pfm (floats), .ppm/.pgm (8 bits): data is
 * channels (1 or 3) floats a pixel, row 0 at the top.  Atomic (a temporary file, renamed).  Returns
 * 0, -1 with errno-style message in err for an I/O failure, -2 for an unknown extension. */
int isf_write_image_file(const char *path, int width, int height, int channels, const float *data, char *err,
                         size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
