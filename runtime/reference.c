/*
 * The reference: the ray caster's search made exact (ROOT_EXACT in raycast.c: no early exit at an
 * interval whose ends have the same sign, roots refined to near machine precision) and, with samples > 1,
 * the colour of each pixel averaged over k x k rays spread evenly over it; its depth, normal and
 * coverage stay those of the centre ray.
 */
#include "render_internal.h"

/* The supersampled colour of pixel (i, j), into ss_rgb: k x k rays spread evenly over the pixel, their
 * searches side by side, RAY_BATCH at a time (first_roots). */
void reference_samples(worker *w, int i, int j) {
    isf_renderer *r = w->r;
    uint64_t p = (uint64_t)j * (uint64_t)r->cam.width + (uint64_t)i;
    int k = r->opt.samples;
    double sum[3] = {0, 0, 0};
    root_search s[RAY_BATCH], *sp[RAY_BATCH];
    for (int q = 0; q < RAY_BATCH; q++) sp[q] = &s[q];
    for (int first = 0; first < k * k; first += RAY_BATCH) {
        int n = k * k - first < RAY_BATCH ? k * k - first : RAY_BATCH;
        for (int q = 0; q < n; q++) {
            int a = (first + q) / k, b = (first + q) % k;
            double us = i + (b + 0.5) / k, vs = j + (a + 0.5) / k, ds[3];
            ray_dir(r, us, vs, ds);
            root_begin(&s[q], r, r->root_spec, us, vs, ROOT_EXACT, ds, r->t_near);
        }
        first_roots(w, sp, n);
        for (int q = 0; q < n; q++) {
            float rgb[3];
            if (s[q].result == 1) {
                double x[3] = {r->cam.o[0] + s[q].t * s[q].d[0], r->cam.o[1] + s[q].t * s[q].d[1],
                               r->cam.o[2] + s[q].t * s[q].d[2]};
                double out[4];
                point_at(w, PLAIN, x, out);
                shade_color(r, x, out + 1, rgb, NULL);
            } else {
                for (int c = 0; c < 3; c++) rgb[c] = (float)r->shade.background[c];
            }
            for (int c = 0; c < 3; c++) sum[c] += rgb[c];
        }
    }
    for (int c = 0; c < 3; c++) r->ss_rgb[3 * p + c] = (float)(sum[c] / (k * k));
}
