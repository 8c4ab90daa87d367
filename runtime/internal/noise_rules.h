/*
 * The noises' shared rAA part (runtime/noise.c, runtime/raa_lanes.c): the helpers of Perlin's mean-value
 * form and of the fractal sums, written once for the sums one region at a time (noise.c) and over a batch
 * of regions (raa_lanes.c, whose vector loops need them inline and without a branch).
 */
#ifndef ISF_NOISE_RULES_H
#define ISF_NOISE_RULES_H

#include "raa_rules.h"

#include "isf/noise.h"

#include <stdint.h>

/* The point functions' own error (value and gradient), which every form covers. */
#define POINT_ERR 1e-13
#define GRAD_ERR 1e-12

/* An upper bound of the Euclidean radius of the region: |p - c|^2 <= sum of the coordinates' radii^2. */
ALWAYS_INLINE double region_radius(const isf_raa in[3]) {
    double r2 = 0;
    for (int k = 0; k < 3; k++) {
        double r = up(rad(&in[k]));
        r2 += r * r;
    }
    return up(sqrt(up(r2)));
}

/* z = v + sum_k g_k (x_k - c_k) +- e, with the rounding of the coefficients added to k (top where it
 * overflows). */
ALWAYS_INLINE void affine_around(isf_raa *z, const isf_raa in[3], double v, const double g[3], double e) {
    isf_raa r;
    r.c = v;
    r.u = g[0] * in[0].u + g[1] * in[1].u + g[2] * in[2].u;
    r.v = g[0] * in[0].v + g[1] * in[1].v + g[2] * in[2].v;
    r.t = g[0] * in[0].t + g[1] * in[1].t + g[2] * in[2].t;
    double kk = fabs(g[0]) * in[0].k + fabs(g[1]) * in[1].k + fabs(g[2]) * in[2].k;
    double mag = 0;
    for (int k = 0; k < 3; k++) mag += fabs(g[k]) * (fabs(in[k].u) + fabs(in[k].v) + fabs(in[k].t));
    r.k = up(kk + e + 4 * U * (mag + fabs(v)));
    set_neutral(&r); /* (the hull: the affine range) */
    isf_raa t;
    set_top(&t);
    select_raa(z, fabs(r.c) + rad(&r) < INFINITY, &r, &t);
}

/* z = v +- e (centre value and a radius). */
ALWAYS_INLINE void centred(isf_raa *z, double v, double e) {
    isf_raa r, t;
    r.c = v;
    r.u = r.v = r.t = 0;
    r.k = up(e + 2 * U * fabs(v));
    set_neutral(&r); /* (the hull: the affine range) */
    set_top(&t);
    select_raa(z, fabs(v) + e < INFINITY, &r, &t);
}

/* Perlin's noise anywhere: |n| <= its bound. */
ALWAYS_INLINE void perlin_global(isf_raa *z) { centred(z, 0.0, ISF_PERLIN_BOUND + POINT_ERR); }

/* Whichever of a and b has the smaller radius. */
ALWAYS_INLINE void narrower(isf_raa *z, const isf_raa *a, const isf_raa *b) {
    select_raa(z, radius_of(a) <= radius_of(b), a, b);
}

/* Perlin's mean-value form over the region q (every coordinate affine, r its radius), from the point
 * function's value v and gradient g at the centre: n(p) = n(c) + grad n(c) . (p - c) +- H |p - c|^2 / 2,
 * or the global bound where that is narrower. */
ALWAYS_INLINE void perlin_mean_value(isf_raa *z, const isf_raa q[3], double r, double v, const double g[3]) {
    double e = 0.5 * ISF_PERLIN_HESSIAN * r * r + 2 * POINT_ERR + GRAD_ERR * 3 * r;
    isf_raa mv, gl;
    affine_around(&mv, q, v, g, e);
    perlin_global(&gl);
    narrower(z, &mv, &gl);
}

/* Whether a fractal sum over a region of radius r stops before the octave of frequency freq: past B/L
 * octave radii the Lipschitz form is wider than the global bound, and every finer octave's too (their
 * radii only grow), so they add no more than their amplitude times it (skip: octave skipping is on). */
ALWAYS_INLINE int octave_stops(int skip, double r, double freq) {
    return skip && r * freq * (1 + 1e-9) > ISF_PERLIN_BOUND / ISF_PERLIN_LIPSCHITZ;
}

/* noise.c's parts of the fractal sums that the batch form shares: the tail of the octaves from `from` on
 * (amp: octave from's amplitude) added to *sum as an interval; whether octave skipping is on; the
 * counters of octaves evaluated and skipped. */
void isf__fractal_tail(isf_raa *sum, int kind, int from, int octaves, double amp, double gain);
int isf__octave_skipping(void);
void isf__count_octaves(uint64_t evaluated, uint64_t skipped);

#endif
