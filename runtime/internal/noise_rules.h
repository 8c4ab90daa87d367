/*
 * The noises' shared rAA part (runtime/noise.c, runtime/raa_lanes.c): the helpers of Perlin's mean-value
 * form and of the fractal sums, written once for the sums one region at a time (noise.c) and over a batch
 * of regions (raa_lanes.c, whose vector loops need them inline and without a branch).
 */
#ifndef ISF_NOISE_RULES_H
#define ISF_NOISE_RULES_H

#include "raa_rules.h"

#include "isf/noise.h"

#include <stddef.h>
#include <stdint.h>

/* The point functions' own error (value and gradient), which every form covers. */
#define POINT_ERR 1e-13
#define GRAD_ERR 1e-12
/* and per entry of the Hessian (perlin_point_hess): bilinear interpolations of edge terms of at most 16 in
 * magnitude, each about 10 operations, so within 16 * 16 * 16 * 2^-53 of the exact, far below this */
#define HESS_ERR 1e-11

/* ---- Perlin's improved noise: the point function's arithmetic, for one point and for a batch ---- */

/* Ken Perlin's permutation, from "Improving Noise" (2002). */
/* (32 bits an entry: a batch gathers them) */
static const uint32_t PERM[256] = {
    151, 160, 137, 91,  90,  15,  131, 13,  201, 95,  96,  53,  194, 233, 7,   225, 140, 36,  103, 30,  69,  142,
    8,   99,  37,  240, 21,  10,  23,  190, 6,   148, 247, 120, 234, 75,  0,   26,  197, 62,  94,  252, 219, 203,
    117, 35,  11,  32,  57,  177, 33,  88,  237, 149, 56,  87,  174, 20,  125, 136, 171, 168, 68,  175, 74,  165,
    71,  134, 139, 48,  27,  166, 77,  146, 158, 231, 83,  111, 229, 122, 60,  211, 133, 230, 220, 105, 92,  41,
    55,  46,  245, 40,  244, 102, 143, 54,  65,  25,  63,  161, 1,   216, 80,  73,  209, 76,  132, 187, 208, 89,
    18,  169, 200, 196, 135, 130, 116, 188, 159, 86,  164, 100, 109, 198, 173, 186, 3,   64,  52,  217, 226, 250,
    124, 123, 5,   202, 38,  147, 118, 126, 255, 82,  85,  212, 207, 206, 59,  227, 47,  16,  58,  17,  182, 189,
    28,  42,  223, 183, 170, 213, 119, 248, 152, 2,   44,  154, 163, 70,  221, 153, 101, 155, 167, 43,  172, 9,
    129, 22,  39,  253, 19,  98,  108, 110, 79,  113, 224, 232, 178, 185, 112, 104, 218, 246, 97,  228, 251, 34,
    242, 193, 238, 210, 144, 12,  191, 179, 162, 241, 81,  51,  145, 235, 249, 14,  239, 107, 49,  192, 214, 31,
    181, 199, 106, 157, 184, 84,  204, 176, 115, 121, 50,  45,  127, 4,   150, 254, 138, 236, 205, 93,  222, 114,
    67,  29,  24,  72,  243, 141, 128, 195, 78,  66,  215, 61,  156, 180};

ALWAYS_INLINE uint64_t mix64(uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* The 16 cases of the reference implementation's grad(): u = h < 8 ? x : y, v = h < 4 ? y : (h == 12 or
 * 14 ? x : z), the result (h & 1 ? -u : u) + (h & 2 ? -v : v): as vectors (12 directions, 4 twice). */
static const double GRAD[16][3] = {{1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
                                   {1, 0, -1}, {-1, 0, -1}, {0, 1, 1},  {0, -1, 1}, {0, 1, -1}, {0, -1, -1},
                                   {1, 1, 0},  {0, -1, 1}, {-1, 1, 0}, {0, -1, -1}};

ALWAYS_INLINE double fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }
ALWAYS_INLINE double dfade(double t) { return 30 * t * t * (t * (t - 2) + 1); }
ALWAYS_INLINE double ddfade(double t) { return 60 * t * (t * (2 * t - 3) + 1); }
ALWAYS_INLINE double lerp(double t, double a, double b) { return a + t * (b - a); }
/* trilinear interpolation of the 8 corner values a[c] with weights u, v, w */
ALWAYS_INLINE double tri(const double a[8], double u, double v, double w) {
    return lerp(w, lerp(v, lerp(u, a[0], a[1]), lerp(u, a[2], a[3])), lerp(v, lerp(u, a[4], a[5]), lerp(u, a[6], a[7])));
}

/* A seed's offsets of the lattice (its low 24 bits). */
ALWAYS_INLINE uint32_t perlin_seed(int seed) { return (uint32_t)mix64((uint64_t)(int64_t)seed); }

/* The gradient indices (into GRAD) of the 8 corners of lattice cell (X, Y, Z), corner c = cx + 2 cy + 4 cz,
 * from the cell's coordinates modulo 2^32: every sum here is only ever read modulo 256, which the low
 * bits of the coordinates decide. */
ALWAYS_INLINE void perlin_hashes(uint32_t X, uint32_t Y, uint32_t Z, uint32_t s, uint32_t h[8]) {
    X += s & 255, Y += (s >> 8) & 255, Z += (s >> 16) & 255;
    uint32_t A = PERM[X & 255] + Y, AA = PERM[A & 255] + Z, AB = PERM[(A + 1) & 255] + Z;
    uint32_t B = PERM[(X + 1) & 255] + Y, BA = PERM[B & 255] + Z, BB = PERM[(B + 1) & 255] + Z;
    h[0] = PERM[AA & 255] & 15, h[1] = PERM[BA & 255] & 15, h[2] = PERM[AB & 255] & 15, h[3] = PERM[BB & 255] & 15;
    h[4] = PERM[(AA + 1) & 255] & 15, h[5] = PERM[(BA + 1) & 255] & 15, h[6] = PERM[(AB + 1) & 255] & 15;
    h[7] = PERM[(BB + 1) & 255] & 15;
}

/* The lattice cell of p (its lowest corner fl) and p's offset t in it. */
ALWAYS_INLINE void perlin_cell_of(const double p[3], double fl[3], double t[3]) {
    for (int k = 0; k < 3; k++) {
        fl[k] = floor(p[k]);
        t[k] = p[k] - fl[k];
    }
}

/* The noise at offset t in [0, 1)^3 of a cell whose corners' gradients are h, without its gradient:
 * perlin_point_hess's value, the same double with fewer operations (each corner's offset is t or t - 1
 * by its bits, t - 0 being t; each corner's gradient read where it is used, not transposed first). */
ALWAYS_INLINE double perlin_point_value(const double t[3], const uint32_t h[8]) {
    double a[8];
    const double x1 = t[0] - 1, y1 = t[1] - 1, z1 = t[2] - 1;
#define ISF_CORNER(c, dx, dy, dz)                                                                                   \
    do {                                                                                                           \
        const double *g_ = GRAD[h[c]];                                                                             \
        a[c] = g_[0] * (dx) + g_[1] * (dy) + g_[2] * (dz);                                                        \
    } while (0)
    ISF_CORNER(0, t[0], t[1], t[2]);
    ISF_CORNER(1, x1, t[1], t[2]);
    ISF_CORNER(2, t[0], y1, t[2]);
    ISF_CORNER(3, x1, y1, t[2]);
    ISF_CORNER(4, t[0], t[1], z1);
    ISF_CORNER(5, x1, t[1], z1);
    ISF_CORNER(6, t[0], y1, z1);
    ISF_CORNER(7, x1, y1, z1);
#undef ISF_CORNER
    return tri(a, fade(t[0]), fade(t[1]), fade(t[2]));
}

/* The noise at offset t in [0, 1)^3 of a cell whose corners' gradients are h, its gradient into grad
 * (when not NULL), and its Hessian into hess (when not NULL; xx, yy, zz, xy, xz, yz: needs grad). */
ALWAYS_INLINE double perlin_point_hess(const double t[3], const uint32_t h[8], double *grad, double *hess) {
    /* the corners' gradients by component (gc[k][c]: component k of corner c's) */
    double gc[3][8];
    for (int c = 0; c < 8; c++)
        for (int k = 0; k < 3; k++) gc[k][c] = GRAD[h[c]][k];
    double a[8];
    for (int c = 0; c < 8; c++) {
        double d0 = t[0] - (c & 1), d1 = t[1] - ((c >> 1) & 1), d2 = t[2] - ((c >> 2) & 1);
        a[c] = gc[0][c] * d0 + gc[1][c] * d1 + gc[2][c] * d2;
    }
    double u = fade(t[0]), v = fade(t[1]), w = fade(t[2]);
    double n = tri(a, u, v, w);
    if (grad) {
        /* dn/dt_k = fade'(t_k) * (dn/du_k) + (the trilinear interpolation of the gradients' k-th components) */
        double du = dfade(t[0]), dv = dfade(t[1]), dw = dfade(t[2]);
        double nu = lerp(w, lerp(v, a[1] - a[0], a[3] - a[2]), lerp(v, a[5] - a[4], a[7] - a[6]));
        double nv = lerp(w, lerp(u, a[2] - a[0], a[3] - a[1]), lerp(u, a[6] - a[4], a[7] - a[5]));
        double nw = lerp(v, lerp(u, a[4] - a[0], a[5] - a[1]), lerp(u, a[6] - a[2], a[7] - a[3]));
        grad[0] = du * nu + tri(gc[0], u, v, w);
        grad[1] = dv * nv + tri(gc[1], u, v, w);
        grad[2] = dw * nw + tri(gc[2], u, v, w);
        if (hess) {
            /* n = sum over corners of W_c a_c, W_c the product of each axis' weight (fade, or 1 - fade, by
             * the corner's bit) and a_c linear with gradient gc: d2(W a) = (d2 W) a + dW g + dW g.  Summed
             * over an axis' two bits, the weights give a lerp, their derivatives fade' times the
             * difference along the axis; so every entry is made of the differences along the cell's edges
             * (x edges: index by + 2 bz, y edges bx + 2 bz, z edges bx + 2 by) of a and of gc. */
            double ddu = ddfade(t[0]), ddv = ddfade(t[1]), ddw = ddfade(t[2]);
            double ax[4], ay[4], az[4], gxx[4], gyx[4], gzx[4], gxy[4], gyy[4], gzy[4], gxz[4], gyz[4], gzz[4];
            for (int e = 0; e < 4; e++) {
                int lo = e & 1, hi = e >> 1;
                int x0 = 2 * lo + 4 * hi, y0 = lo + 4 * hi, z0 = lo + 2 * hi;
                ax[e] = a[x0 + 1] - a[x0], gxx[e] = gc[0][x0 + 1] - gc[0][x0], gyx[e] = gc[1][x0 + 1] - gc[1][x0],
                gzx[e] = gc[2][x0 + 1] - gc[2][x0];
                ay[e] = a[y0 + 2] - a[y0], gxy[e] = gc[0][y0 + 2] - gc[0][y0], gyy[e] = gc[1][y0 + 2] - gc[1][y0],
                gzy[e] = gc[2][y0 + 2] - gc[2][y0];
                az[e] = a[z0 + 4] - a[z0], gxz[e] = gc[0][z0 + 4] - gc[0][z0], gyz[e] = gc[1][z0 + 4] - gc[1][z0],
                gzz[e] = gc[2][z0 + 4] - gc[2][z0];
            }
#define ISF_BILERP(s, r, f) lerp(r, lerp(s, (f)[0], (f)[1]), lerp(s, (f)[2], (f)[3]))
            double fx[4], fy[4], fz[4];
            for (int e = 0; e < 4; e++) {
                fx[e] = ddu * ax[e] + 2 * du * gxx[e];
                fy[e] = ddv * ay[e] + 2 * dv * gyy[e];
                fz[e] = ddw * az[e] + 2 * dw * gzz[e];
            }
            hess[0] = ISF_BILERP(v, w, fx);
            hess[1] = ISF_BILERP(u, w, fy);
            hess[2] = ISF_BILERP(u, v, fz);
            hess[3] = (du * dv * lerp(w, ax[1] - ax[0], ax[3] - ax[2]) + du * ISF_BILERP(v, w, gyx)) +
                      dv * ISF_BILERP(u, w, gxy);
            hess[4] = (du * dw * lerp(v, ax[2] - ax[0], ax[3] - ax[1]) + du * ISF_BILERP(v, w, gzx)) +
                      dw * ISF_BILERP(u, v, gxz);
            hess[5] = (dv * dw * lerp(u, ay[2] - ay[0], ay[3] - ay[1]) + dv * ISF_BILERP(u, w, gzy)) +
                      dw * ISF_BILERP(u, v, gyz);
#undef ISF_BILERP
        }
    }
    return n;
}

/* ---- the rAA forms' helpers ---- */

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

/* The remainder of a noise's mean-value form to second order, R(p) = n(p) - v - g . (p - c) for p in the
 * region q around its centre c (v and g the point function's doubles there; their errors and that of the
 * point function at p are the caller's), from the Hessian h at c (within herr per entry):
 *   R(p) = d^T H d / 2 + R3,   d = p - c,   |R3| <= |D3 n [d, d, d]| / 6 somewhere on the segment,
 * Taylor's formula with its integral remainder, which holds because the noises are C2 and piecewise
 * polynomials (Perlin's on each lattice cell, sparse noise's kernel inside and outside its support).
 * With d = A e + kappa (A the coordinates' coefficients of the region's parameters e in [-1, 1]^3,
 * |kappa_k| <= the private parts k), d^T H d / 2 = e^T M e / 2 + kappa^T H A e + kappa^T H kappa / 2,
 * M = A^T H A: each square e_a^2 lies in [0, 1], each product e_a e_b in [-1, 1].  The third
 * derivatives are bounded entry by entry (third: |d3/dxi3|, |d3/dxi2 dxj|, |d3/dx dy dz|, with |d_k| at
 * most the coordinate's radius) and as a whole (|D3 n [d, d, d]| <= iso |d|^3).  Into [*lo, *hi], with
 * the rounding of this arithmetic. */
ALWAYS_INLINE void second_order_range(const isf_raa q[3], const double h[6], double herr, const double third[3],
                                      double iso, double *lo, double *hi) {
    const double H[3][3] = {{h[0], h[3], h[4]}, {h[3], h[1], h[5]}, {h[4], h[5], h[2]}};
    double A[3][3], Ra[3], R[3], S = 0, hmax = 0;
    for (int k = 0; k < 3; k++) {
        A[k][0] = q[k].u, A[k][1] = q[k].v, A[k][2] = q[k].t;
        Ra[k] = fabs(q[k].u) + fabs(q[k].v) + fabs(q[k].t);
        R[k] = up(Ra[k] + q[k].k);
        S += Ra[k];
    }
    for (int i = 0; i < 6; i++) hmax = fabs(h[i]) > hmax ? fabs(h[i]) : hmax;
    /* M = A^T (H A) */
    double B[3][3], M[3][3];
    for (int j = 0; j < 3; j++)
        for (int a = 0; a < 3; a++) B[j][a] = H[j][0] * A[0][a] + H[j][1] * A[1][a] + H[j][2] * A[2][a];
    for (int a = 0; a < 3; a++)
        for (int b = a; b < 3; b++) M[a][b] = A[0][a] * B[0][b] + A[1][a] * B[1][b] + A[2][a] * B[2][b];
    double ql = 0, qh = 0;
    for (int a = 0; a < 3; a++) {
        double m = 0.5 * M[a][a];
        ql += m < 0 ? m : 0.0, qh += m > 0 ? m : 0.0;
        for (int b = a + 1; b < 3; b++) ql -= fabs(M[a][b]), qh += fabs(M[a][b]);
    }
    /* the entries of M against the exact Hessian's: each |A_ja H_jk A_kb| summed is at most hmax times the
     * columns' norms, whose products sum to at most S^2, so HESS_ERR S^2, and 16 roundings of that size */
    double slack = (herr + 16 * U * hmax) * S * S;
    double kx = 0;
    for (int j = 0; j < 3; j++)
        for (int k = 0; k < 3; k++) kx += q[j].k * (fabs(H[j][k]) + herr) * (Ra[k] + 0.5 * q[k].k);
    /* |D3 n [d, d, d]| <= III sum R_a^3 + 3 IIJ sum_{a != b} R_a^2 R_b + 6 IJK R_0 R_1 R_2 + iso |d|^3 */
    double s1 = R[0] + R[1] + R[2], s2 = R[0] * R[0] + R[1] * R[1] + R[2] * R[2];
    double s3 = R[0] * R[0] * R[0] + R[1] * R[1] * R[1] + R[2] * R[2] * R[2];
    double s21 = s2 * s1 - s3; /* (at least 0, up to rounding) */
    double cub = third[0] * s3 + 3 * third[1] * (s21 > 0 ? s21 : 0.0) + 6 * third[2] * (R[0] * R[1] * R[2]) +
                 iso * (s2 * sqrt(s2));
    double e = up(up(kx) + up(cub / 6) + up(slack) + 16 * U * (fabs(ql) + fabs(qh) + kx + cub));
    *lo = ql - e;
    *hi = qh + e;
    if (!(fabs(ql) + fabs(qh) + e < INFINITY)) *lo = -INFINITY, *hi = INFINITY; /* (nothing known) */
}

ALWAYS_INLINE void perlin_second_order(const isf_raa q[3], const double h[6], double *lo, double *hi) {
    const double third[3] = {ISF_PERLIN_THIRD_III, ISF_PERLIN_THIRD_IIJ, ISF_PERLIN_THIRD_IJK};
    second_order_range(q, h, HESS_ERR, third, 0.0, lo, hi);
}

/* The second-order form is used on regions of radius (lattice units) between these: below, it is less
 * than 3 % narrower than the plain form; above, the global bound is narrower than both. */
#define SECOND_ORDER_FROM 0.004
#define SECOND_ORDER_TO 0.45
ALWAYS_INLINE int second_order_helps(double r) { return r > SECOND_ORDER_FROM && r < SECOND_ORDER_TO; }

/* A mean-value form's centre value and radius from the second-order remainder [lo, hi] (R(p) = n(p) - v -
 * g . (p - c)), with err the point functions' errors (at the centre and at p) and e the plain form's
 * radius, which also bounds R: each side takes the narrower bound, and the form is centred on v plus the
 * remainder's midpoint (its rounding in the radius). */
ALWAYS_INLINE void second_order_centre(double v, double e, double lo, double hi, double err, double *vc,
                                       double *half) {
    double pad = up(err + 2 * U * (fabs(lo) + fabs(hi))); /* (and the rounding of these two) */
    lo -= pad, hi += pad;
    lo = lo > -e ? lo : -e; /* (the narrower side of each; not a NaN, as fmax and fmin) */
    hi = hi < e ? hi : e;
    double mid = 0.5 * lo + 0.5 * hi;
    *vc = v + mid;
    double a = hi - mid, b = mid - lo;
    *half = up((a > b ? a : b) + 2 * U * (fabs(*vc) + fabs(mid)));
}

/* Perlin's mean-value form over the region q (every coordinate affine, r its radius), from the point
 * function's value v and gradient g at the centre: n(p) = n(c) + grad n(c) . (p - c) +- H |p - c|^2 / 2,
 * or the global bound where that is narrower.  With the Hessian h at the centre (not NULL), the
 * remainder is also bounded to second order (perlin_second_order), and each side takes the narrower
 * of the two bounds (both hold): at a tenth of the feature size that is 1.6 times narrower. */
ALWAYS_INLINE void perlin_mean_value(isf_raa *z, const isf_raa q[3], double r, double v, const double g[3],
                                     const double *h) {
    double e = 0.5 * ISF_PERLIN_HESSIAN * r * r + 2 * POINT_ERR + GRAD_ERR * 3 * r;
    double vc = v, half = e;
    if (h && second_order_helps(r)) {
        double lo, hi;
        perlin_second_order(q, h, &lo, &hi);
        second_order_centre(v, e, lo, hi, 2 * POINT_ERR + GRAD_ERR * 3 * r, &vc, &half);
    }
    isf_raa mv, gl;
    affine_around(&mv, q, vc, g, half);
    perlin_global(&gl);
    narrower(z, &mv, &gl);
}

/* Whether a fractal sum over a region of radius r stops before the octave of frequency freq (skip:
 * octave skipping is on; so: Perlin's second-order form is on): every octave from there on adds no more
 * than its amplitude times the global bound, without being evaluated.  Past B/L octave radii the
 * Lipschitz form and the plain mean-value form are wider than the global bound, and every finer octave's
 * too (their radii only grow); the second-order form is narrower up to about 0.45 (SECOND_ORDER_TO), and
 * measured (BENCHMARKS.md, "Noise: the second-order forms"), stopping at 0.25 evaluates 25 % fewer cells
 * on the fBm scenes than at B/L, for about as many octaves. */
#define OCTAVE_STOP_SECOND_ORDER 0.25
ALWAYS_INLINE int octave_stops(int skip, double r, double freq, int so) {
    return skip && r * freq * (1 + 1e-9) > (so ? OCTAVE_STOP_SECOND_ORDER : ISF_PERLIN_BOUND / ISF_PERLIN_LIPSCHITZ);
}

/* noise.c's parts of the fractal sums that the batch form shares: the tail of the octaves from `from` on
 * (amp: octave from's amplitude) added to *sum as an interval; whether octave skipping is on; the
 * counters of octaves evaluated and skipped. */
void isf__fractal_tail(isf_raa *sum, int kind, int from, int octaves, double amp, double gain);
/* Perlin's point function at n <= ISF_LANES points, each with its seed, side by side (raa_lanes.c): the
 * doubles of isf_perlin; g NULL: the values alone (for the value kernels), without the gradients' work. */
void isf__perlin_points(int n, const double q[3][ISF_LANES], const int *seeds, double *v, double g[3][ISF_LANES]);
/* Under a level of detail (isf_raa_fractal_lod): the octaves before the first that the footprints
 * [flo, fhi] may drop, and the tail from `from` on (amp and freq: octave from's), which is
 * isf__fractal_tail's where the range drops none. */
int isf__lod_prefix(double flo, double fhi, int octaves, double lacunarity);
/* The highest frequency of the octaves, and whether a range of footprints keeps all of them there (then
 * it keeps every octave: the sum has no cut). */
double isf__lod_top_frequency(int octaves, double lacunarity);
int isf__lod_keeps_all(double top, double flo, double fhi);
/* The footprints f as the fractal sums judge them, one region or a batch: [0, 0] where their hull keeps
 * every octave (top: isf__lod_top_frequency), else their range (the constant 0 of a render without a
 * level of detail has a neutral hull and the range [0, 0]). */
ALWAYS_INLINE void lod_footprints(const isf_raa *f, double top, double *flo, double *fhi) {
    *flo = *fhi = 0;
    if (!isf__lod_keeps_all(top, f->lo, f->hi)) isf_raa_range(f, flo, fhi);
}
void isf__fractal_tail_lod(isf_raa *sum, int kind, int from, int octaves, double amp, double freq, double lacunarity,
                           double gain, double flo, double fhi);
int isf__octave_skipping(void);
/* Whether Perlin's and sparse noise's rAA forms use the second-order remainder (isf_noise_set_refinement, on
 * by default). */
int isf__second_order(void);
void isf__count_octaves(uint64_t evaluated, uint64_t skipped);

#endif
