/* The error metrics of isf/metrics.h. */
#include "isf/metrics.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int covered(const float *depth, size_t p) { return isfinite(depth[p]) != 0; }

static int cmp_float(const void *a, const void *b) {
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static float clamp01(float v) { return v > 0 ? (v < 1 ? v : 1) : 0; /* NaN to 0 */ }

int isf_compare_images(int width, int height, const float *test_rgb, const float *test_depth, const float *ref_rgb,
                       const float *ref_depth, double pixel_angle, isf_metrics *m) {
    if (!m || width <= 0 || height <= 0 || !test_rgb || !test_depth || !ref_rgb || !ref_depth ||
        !(pixel_angle > 0) || !isfinite(pixel_angle))
        return -1;
    memset(m, 0, sizeof *m);
    m->width = width;
    m->height = height;
    size_t n = (size_t)width * height;
    m->pixels = n;
    float *err = malloc(n * sizeof *err + 1);
    if (!err) return -1;
    double sum = 0, sq = 0;
    size_t nd = 0;
    for (int j = 0; j < height; j++)
        for (int i = 0; i < width; i++) {
            size_t p = (size_t)j * width + i;
            int r = covered(ref_depth, p), t = covered(test_depth, p);
            m->ref_covered += r;
            m->test_covered += t;
            if (t && !r) m->dilation++;
            if (r && !t) m->erosion++;
            if (r) {
                /* the image's border is no outline: only uncovered neighbours inside the image count */
                int outline = (i > 0 && !covered(ref_depth, p - 1)) || (i < width - 1 && !covered(ref_depth, p + 1)) ||
                              (j > 0 && !covered(ref_depth, p - width)) ||
                              (j < height - 1 && !covered(ref_depth, p + width));
                m->silhouette += outline;
            }
            if (r && t) {
                double foot = ref_depth[p] * pixel_angle;
                double e = fabs((double)test_depth[p] - ref_depth[p]) / foot;
                if (!isfinite(e)) e = HUGE_VAL;
                err[nd++] = (float)e;
                sum += e;
            }
            for (int c = 0; c < 3; c++) {
                double d = (double)clamp01(test_rgb[3 * p + c]) - clamp01(ref_rgb[3 * p + c]);
                sq += d * d;
            }
        }
    double base = m->ref_covered ? (double)m->ref_covered : (double)n;
    m->dilation_pct = 100.0 * m->dilation / base;
    m->erosion_pct = 100.0 * m->erosion / base;
    m->coverage_error = m->dilation_pct + m->erosion_pct;
    double sil = m->silhouette ? (double)m->silhouette : 1.0;
    m->dilation_px = m->dilation / sil;
    m->erosion_px = m->erosion / sil;
    m->depth_pixels = nd;
    if (nd) {
        qsort(err, nd, sizeof *err, cmp_float);
        m->depth_mean = sum / nd;
        m->depth_max = err[nd - 1];
        size_t k = (size_t)ceil(0.95 * nd) - 1; /* the nearest-rank percentile */
        m->depth_p95 = err[k < nd ? k : nd - 1];
    }
    double mse = sq / (3.0 * n);
    m->rmse = sqrt(mse);
    m->psnr = mse > 0 ? 10.0 * log10(1.0 / mse) : HUGE_VAL;
    free(err);
    return 0;
}
