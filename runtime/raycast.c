/*
 * The ray caster, the baseline: per pixel the first root along the ray through its centre, isolated
 * with the rAA kernel and refined with the value kernel.  The progressive renderer's leaves, the
 * reference (reference.c) and picking use the same search.
 */
#include "render_internal.h"

#include <math.h>

/* The first root along the ray through the image point (u, v): o + t d, t in [t_start, t_far].
 * Intervals are taken front to back; one that the rAA kernel excludes holds no root, the others are
 * halved.  The ray caster (and a leaf) accepts the first interval that is at most ray_tolerance (1/16)
 * pixel footprints long.  The reference only accepts one whose ends have opposite signs once it is at
 * most 2^-16 footprints long, and halves the others on, down to 2^-40 of the depth (then a tangent:
 * the ranges cannot tell the surface from the ray): an early exit can miss neither a thin feature nor
 * a root in front of another.  A sign change is then refined with the value kernel to near machine
 * precision.  Returns 1 on a hit, with t and
 * the variance of the interval. */
int first_root(worker *w, uint32_t spec, double u, double v, int mode, const double d[3], double t_start,
                      double *t_hit, float *var_hit) {
    struct {
        double a, b;
        uint32_t spec; /* holds over the interval (refined by its parent interval's test) */
    } stack[2 * MAX_LEVEL + 8];
    isf_renderer *r = w->r;
    int sp = 0;
    stack[sp].a = t_start;
    stack[sp].b = r->t_far;
    stack[sp].spec = spec;
    sp++;
    double tol_px = mode == ROOT_RAY ? r->opt.ray_tolerance : mode == ROOT_LEAF ? 1.0 / 16 : 0x1p-16;
    int exact = mode == ROOT_EXACT;
    while (sp > 0) {
        sp--;
        double ta = stack[sp].a, tb = stack[sp].b;
        float var;
        uint32_t held; /* the interval's, refined by its test */
        if (!test_cell(w, stack[sp].spec, u, u, v, v, ta, tb, &var, &held)) continue;
        double tol = tol_px * tb * r->pu_len;
        double mid = 0.5 * (ta + tb);
        int last = !(mid > ta && mid < tb) || sp + 2 > (int)(sizeof stack / sizeof stack[0]) ||
                   (exact && tb - ta <= 0x1p-40 * tb);
        if (tb - ta <= tol || last) {
            double fa = value_at(w, held, d, ta), fb = value_at(w, held, d, tb);
            int change = (fa < 0) != (fb < 0) && !isnan(fa) && !isnan(fb);
            if (change || !exact || last) {
                *t_hit = change ? refine_root(w, held, d, ta, tb, fa, fb, 0x1p-50 * tb, 200) : mid;
                *var_hit = var;
                return 1;
            }
        }
        stack[sp].a = mid;
        stack[sp].b = tb;
        stack[sp].spec = held;
        sp++;
        stack[sp].a = ta;
        stack[sp].b = mid;
        stack[sp].spec = held;
        sp++;
    }
    return 0;
}

/* One ray through the centre of pixel p; the reference with samples > 1 also averages the colour of
 * k x k rays over the pixel (reference.c). */
void cast_ray(worker *w, uint64_t p) {
    isf_renderer *r = w->r;
    int i = (int)(p % r->cam.width), j = (int)(p / r->cam.width);
    int exact = r->opt.method == ISF_METHOD_REFERENCE;
    double u = i + 0.5, v = j + 0.5;
    double d[3], t;
    float var;
    ray_dir(r, u, v, d);
    uint32_t rec = 0;
    if (first_root(w, r->root_spec, u, v, exact ? ROOT_EXACT : ROOT_RAY, d, r->t_near, &t, &var)) {
        double x[3] = {r->cam.o[0] + t * d[0], r->cam.o[1] + t * d[1], r->cam.o[2] + t * d[2]};
        double out[4];
        point_at(w, PLAIN, x, out);
        rec = shade_point(w, x, out + 1, var);
        if (rec) rec_at(r, rec)->depth = (float)(t * norm3(d));
    }
    r->pix[p] = rec;
    if (r->ss_rgb) reference_samples(w, i, j);
}

int isf_renderer_pick(isf_renderer *r, double u, double v, double *distance, double point[3]) {
    if (!r) return 0;
    pthread_mutex_lock(&r->mu);
    int hit = 0;
    if (!r->empty && isfinite(u) && isfinite(v)) {
        double d[3], t;
        float var;
        ray_dir(r, u, v, d);
        hit = first_root(&r->w[0], r->root_spec, u, v, ROOT_EXACT, d, r->t_near, &t, &var);
        if (hit) {
            if (distance) *distance = t * norm3(d);
            if (point)
                for (int k = 0; k < 3; k++) point[k] = r->cam.o[k] + t * d[k];
        }
    }
    pthread_mutex_unlock(&r->mu);
    return hit;
}
