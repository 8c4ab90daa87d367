/*
 * The reference: the ray caster's search made exact (ROOT_EXACT in raycast.c: no early exit at an
 * interval whose ends have the same sign, roots refined to near machine precision) and, with samples > 1,
 * the colour of each pixel averaged over k x k rays spread evenly over it; its depth, normal and
 * coverage stay those of the centre ray.
 */
#include "render_internal.h"

/* The supersampled colour of pixel (i, j), into ss_rgb. */
void reference_samples(worker *w, int i, int j) {
    isf_renderer *r = w->r;
    uint64_t p = (uint64_t)j * (uint64_t)r->cam.width + (uint64_t)i;
    /* the reference's supersampled colour: k x k rays spread evenly over the pixel */
    int k = r->opt.samples;
    double sum[3] = {0, 0, 0};
    for (int a = 0; a < k; a++)
        for (int b = 0; b < k; b++) {
            double us = i + (b + 0.5) / k, vs = j + (a + 0.5) / k;
            double ds[3], ts;
            float vars, rgb[3];
            ray_dir(r, us, vs, ds);
            if (first_root(w, r->root_spec, us, vs, ROOT_EXACT, ds, r->t_near, &ts, &vars)) {
                double x[3] = {r->cam.o[0] + ts * ds[0], r->cam.o[1] + ts * ds[1], r->cam.o[2] + ts * ds[2]};
                double out[4];
                point_at(w, PLAIN, x, out);
                shade_color(r, x, out + 1, rgb, NULL);
            } else {
                for (int c = 0; c < 3; c++) rgb[c] = (float)r->shade.background[c];
            }
            for (int c = 0; c < 3; c++) sum[c] += rgb[c];
        }
    for (int c = 0; c < 3; c++) r->ss_rgb[3 * p + c] = (float)(sum[c] / (k * k));
}
