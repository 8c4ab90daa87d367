/*
 * isf/metrics.h: the error of a rendered image against a reference (the benchmark's metrics, and
 * isfc compare).
 *
 * A pixel is covered when its depth is finite (the renderers write +inf for the background).
 *   coverage error: pixels covered in one image and not the other, split into dilation (covered in the
 *     test image only) and erosion (covered in the reference only); as counts, as a percentage of the
 *     pixels the reference covers (of all pixels when it covers none), and in pixels of silhouette:
 *     the count divided by the length of the reference's silhouette (its covered pixels with an
 *     uncovered 4-neighbour), i.e. the mean width of the band of wrong pixels along the outline;
 *   depth error, over the pixels both cover: |d_test - d_ref| in units of the pixel footprint at that
 *     depth, d_ref * pixel_angle (pixel_angle: a pixel's size at distance 1 at the image centre,
 *     2 tan(fov / 2) / height): mean, 95th percentile and maximum;
 *   shaded-image error: RMSE of the rgb values clamped to [0, 1], over every pixel and channel, and
 *     PSNR = 10 log10(1 / MSE) in dB (+inf for identical images).
 */
#ifndef ISF_METRICS_H
#define ISF_METRICS_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct isf_metrics {
    int width, height;
    uint64_t pixels;
    uint64_t ref_covered, test_covered;
    uint64_t dilation, erosion;      /* pixels covered only by the test image / only by the reference */
    double coverage_error;           /* (dilation + erosion), in % of the reference's covered pixels */
    double dilation_pct, erosion_pct;
    uint64_t silhouette;             /* the reference's outline, in pixels */
    double dilation_px, erosion_px;  /* dilation and erosion over the silhouette length, in pixels */
    uint64_t depth_pixels;           /* pixels covered by both */
    double depth_mean, depth_p95, depth_max; /* in pixel footprints; 0 when depth_pixels is 0 */
    double rmse, psnr;
} isf_metrics;

/* Compares a test image with a reference of the same size (rgb: 3 floats a pixel; depth: 1; row-major).
 * Returns 0, or -1 when an argument is invalid (or memory runs out). */
int isf_compare_images(int width, int height, const float *test_rgb, const float *test_depth, const float *ref_rgb,
                       const float *ref_depth, double pixel_angle, isf_metrics *out);

#ifdef __cplusplus
}
#endif
#endif
