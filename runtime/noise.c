/*
 * Procedural noise, point and rAA (see isf/noise.h for the definitions and the choice of forms).
 *
 * Rounding.  The rAA forms enclose the exact noise over the region, and the point functions compute it
 * in doubles: about 50 operations on values of magnitude at most 8 for a value (100 on magnitudes
 * at most 16 for a gradient component), so a point function is within POINT_ERR of the exact value
 * and within GRAD_ERR per gradient component; every form adds POINT_ERR (and the centre's own errors
 * where it uses the centre's value and gradient).  The noises' lattice coordinates are integers
 * computed with floor, exactly; the offset of a point inside its cell, x - floor(x), is exact for
 * |x| >= 1 and off by at most U otherwise, which POINT_ERR covers (times the Lipschitz constants).
 * Inputs scaled by a fractal's frequencies are scaled by isf_raa_scale, whose margin covers the point
 * function's own rounding of p * frequency.
 */
#include "isf/noise.h"
#include "noise_rules.h" /* (the rules' inline helpers, and the noises' shared with their batch forms) */

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

/* The error of sparse_eval's Hessian, per entry: at most 81 impulses' terms of at most 30 |w| <= 30, each
 * about 10 operations, times the scale: far below this. */
#define SPARSE_HESS_ERR 1e-10

/* ---------------------------------------------------------------------------------------------- */
/* tables and hashes (the permutation and Perlin's gradients: noise_rules.h)                      */

const uint32_t *isf_perlin_permutation(void) { return PERM; }

/* Spatial hashing: each coordinate times an odd constant, combined, then mixed twice. */
static inline uint64_t noise_hash(int64_t i, int64_t j, int64_t k, int seed) {
    uint64_t h = (uint64_t)i * 0x9E3779B97F4A7C15ull ^ (uint64_t)j * 0xC2B2AE3D27D4EB4Full ^
                 (uint64_t)k * 0x165667B19E3779F9ull ^ ((uint64_t)(uint32_t)seed << 32 | 0x5851F42Du);
    return mix64(mix64(h));
}
uint64_t isf_noise_hash(int64_t i, int64_t j, int64_t k, int seed) { return noise_hash(i, j, k, seed); }

static inline double u01(uint64_t h) { return (double)(h >> 11) * 0x1p-53; }

/* floor(x) as a lattice coordinate: exact below 2^62; beyond, x has no fractional part and any fixed
 * integer will do. */
static inline int64_t lattice(double f) { return fabs(f) < 0x1p62 ? (int64_t)f : (int64_t)fmod(f, 0x1p40); }

static inline int finite3(const double p[3]) { return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]); }

/* ---------------------------------------------------------------------------------------------- */
/* rAA helpers                                                                                    */

/* The rigorous interval of x (bounds with margins, as isf_raa_range). */
static inline void range_of(const isf_raa *x, double *lo, double *hi) { bounds(x, lo, hi); }

/* Whether a coordinate range reaches beyond 2^50: there the lattice forms' loops over cells (doubles
 * stepped by 1) would not advance, and cells are below the coordinates' resolution anyway. */
static int huge_range(const double lo[3], const double hi[3]) {
    for (int k = 0; k < 3; k++)
        if (!(fabs(lo[k]) < 0x1p50 && fabs(hi[k]) < 0x1p50)) return 1;
    return 0;
}

/* z = the interval [lo, hi] (rigorous). */
static void interval(isf_raa *z, double lo, double hi) {
    z->c = 0.5 * lo + 0.5 * hi;
    z->u = z->v = z->t = 0;
    z->k = up(0.5 * hi - 0.5 * lo + 2 * U * (fabs(lo) + fabs(hi)));
    z->lo = lo;
    z->hi = hi;
    if (!(lo > -INFINITY && hi < INFINITY)) set_top(z);
}

static void widen_k(isf_raa *z, double e) {
    if (affine_ok(z)) z->k = up(z->k + e);
    if (z->lo > -INFINITY) z->lo = z->lo - up(e);
    if (z->hi < INFINITY) z->hi = z->hi + up(e);
}

/* x - c for an exact constant c */
static void minus_const(isf_raa *z, const isf_raa *x, double c) {
    isf_raa k;
    isf_raa_const(&k, c);
    sub_rule(z, x, &k);
}

/* The join of z and a, into z (first: *first set, z = a). */
static void join_into(isf_raa *z, const isf_raa *a, int *first) {
    if (*first) {
        *z = *a;
        *first = 0;
    } else {
        isf_raa j;
        isf_raa_join(&j, z, a);
        *z = j;
    }
}

/* ---------------------------------------------------------------------------------------------- */
/* Perlin's improved noise                                                                        */

void isf_perlin_gradient(int h, double g[3]) { memcpy(g, GRAD[h & 15], 3 * sizeof(double)); }

/* The gradients of the 8 corners of lattice cell (X, Y, Z); corner c = cx + 2 cy + 4 cz. */
void isf_perlin_cell_gradients(int64_t X, int64_t Y, int64_t Z, int seed, double g[8][3]) {
    uint32_t h[8];
    perlin_hashes((uint32_t)X, (uint32_t)Y, (uint32_t)Z, perlin_seed(seed), h);
    for (int c = 0; c < 8; c++) memcpy(g[c], GRAD[h[c]], 3 * sizeof(double));
}

/* isf_perlin and isf_perlin_hessian: the gradient into grad and the Hessian into hess where not NULL (the
 * Hessian needs the gradient). */
static double perlin_eval(const double p[3], int seed, double grad[3], double hess[6]) {
    if (!finite3(p)) {
        for (int k = 0; grad && k < 3; k++) grad[k] = NAN;
        for (int k = 0; hess && k < 6; k++) hess[k] = NAN;
        return NAN;
    }
    double fl[3], t[3], g[3];
    perlin_cell_of(p, fl, t);
    uint32_t h[8];
    perlin_hashes((uint32_t)lattice(fl[0]), (uint32_t)lattice(fl[1]), (uint32_t)lattice(fl[2]), perlin_seed(seed), h);
    double n = grad ? perlin_point_hess(t, h, g, hess) : perlin_point_value(t, h);
    if (grad) grad[0] = g[0], grad[1] = g[1], grad[2] = g[2];
    return n;
}

double isf_perlin(const double p[3], int seed, double grad[3]) { return perlin_eval(p, seed, grad, NULL); }

double isf_perlin_hessian(const double p[3], int seed, double grad[3], double hess[6]) {
    return perlin_eval(p, seed, grad, hess);
}

/* fade over an rAA value: 10 t^3 - 15 t^4 + 6 t^5 */
static void fade_raa(isf_raa *z, const isf_raa *t) {
    isf_raa t3, t4, t5, a, b, c, s;
    isf_raa_powi(&t3, t, 3);
    isf_raa_powi(&t4, t, 4);
    isf_raa_powi(&t5, t, 5);
    scale_rule(&a, &t3, 10);
    scale_rule(&b, &t4, -15);
    scale_rule(&c, &t5, 6);
    add_rule(&s, &a, &b);
    add_rule(z, &s, &c);
}

/* lerp(t, a, b) = a + t (b - a) in rAA */
static void lerp_raa(isf_raa *z, const isf_raa *t, const isf_raa *a, const isf_raa *b) {
    isf_raa d, m;
    sub_rule(&d, b, a);
    isf_raa_mul(&m, t, &d);
    add_rule(z, a, &m);
}

/* The formula of lattice cell (X, Y, Z) over the whole region (it is a polynomial: defined, and the
 * noise, on that cell; elsewhere only an extension, which the join with the other cells covers). */
static void perlin_cell_raa(isf_raa *z, const isf_raa in[3], int64_t X, int64_t Y, int64_t Z, double fx, double fy,
                            double fz, int seed) {
    double g[8][3];
    isf_perlin_cell_gradients(X, Y, Z, seed, g);
    isf_raa t[3];
    minus_const(&t[0], &in[0], fx);
    minus_const(&t[1], &in[1], fy);
    minus_const(&t[2], &in[2], fz);
    isf_raa a[8];
    for (int c = 0; c < 8; c++) {
        isf_raa acc;
        isf_raa_const(&acc, 0.0);
        for (int k = 0; k < 3; k++) {
            if (g[c][k] == 0) continue;
            isf_raa d, term, s;
            minus_const(&d, &t[k], (double)((c >> k) & 1));
            scale_rule(&term, &d, g[c][k]);
            add_rule(&s, &acc, &term);
            acc = s;
        }
        a[c] = acc;
    }
    isf_raa u, v, w, l[6];
    fade_raa(&u, &t[0]);
    fade_raa(&v, &t[1]);
    fade_raa(&w, &t[2]);
    lerp_raa(&l[0], &u, &a[0], &a[1]);
    lerp_raa(&l[1], &u, &a[2], &a[3]);
    lerp_raa(&l[2], &u, &a[4], &a[5]);
    lerp_raa(&l[3], &u, &a[6], &a[7]);
    lerp_raa(&l[4], &v, &l[0], &l[1]);
    lerp_raa(&l[5], &v, &l[2], &l[3]);
    lerp_raa(z, &w, &l[4], &l[5]);
}

/* Perlin's noise over the region in[0..2] (isf_raa_perlin_form; the fractal sums call it directly) */
static inline void perlin_raa(isf_raa *z, const isf_raa in[3], int seed, int form) {
    const isf_raa *x = &in[0], *y = &in[1], *w = &in[2];
    if (!affine_ok(x) || !affine_ok(y) || !affine_ok(w)) {
        perlin_global(z); /* noise is bounded everywhere: the whole line is not needed */
        return;
    }
    double r = region_radius(in);
    /* The mean-value form (then the global bound, whichever is narrower) is both the cheapest and, in
     * rAA, the tightest wherever it beats the global bound (bench/noise_tightness: at r = 0.01 its
     * radius is a third of the lattice form's, at a tenth of the cost). */
    if (form == ISF_NOISE_AUTO) form = ISF_NOISE_MEAN_VALUE;
    double lo[3], hi[3]; /* (the coordinates' ranges: the lattice form's cells) */
    if (form == ISF_NOISE_LATTICE) {
        for (int k = 0; k < 3; k++) range_of(&in[k], &lo[k], &hi[k]);
        int64_t span = 1;
        for (int k = 0; k < 3; k++) {
            double cells = floor(hi[k]) - floor(lo[k]) + 1;
            span = cells > 2 ? 1000 : span * (int64_t)cells;
        }
        if (span > 27 || huge_range(lo, hi)) form = ISF_NOISE_LIPSCHITZ;
    }
    double c[3] = {x->c, y->c, w->c};
    switch (form) {
    case ISF_NOISE_MEAN_VALUE: {
        /* n(p) = n(c) + grad n(c) . (p - c) +- H |p - c|^2 / 2 */
        double g[3], h[6];
        int so = isf__second_order() && second_order_helps(r);
        double v = so ? isf_perlin_hessian(c, seed, g, h) : isf_perlin(c, seed, g);
        perlin_mean_value(z, in, r, v, g, so ? h : NULL);
        return;
    }
    case ISF_NOISE_LATTICE: {
        int first = 1;
        for (double X = floor(lo[0]); X <= floor(hi[0]); X += 1)
            for (double Y = floor(lo[1]); Y <= floor(hi[1]); Y += 1)
                for (double Z = floor(lo[2]); Z <= floor(hi[2]); Z += 1) {
                    isf_raa cz;
                    perlin_cell_raa(&cz, in, lattice(X), lattice(Y), lattice(Z), X, Y, Z, seed);
                    join_into(z, &cz, &first);
                }
        widen_k(z, POINT_ERR);
        isf_raa gl;
        perlin_global(&gl);
        isf_raa t = *z;
        narrower(z, &t, &gl);
        return;
    }
    default: {
        double v = isf_perlin(c, seed, NULL);
        isf_raa lip, gl;
        centred(&lip, v, ISF_PERLIN_LIPSCHITZ * r + 2 * POINT_ERR);
        perlin_global(&gl);
        narrower(z, &lip, &gl);
        return;
    }
    }
}

void isf_raa_perlin_form(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed, int form) {
    isf_raa in[3] = {*x, *y, *w};
    perlin_raa(z, in, seed, form);
}

void isf_raa_perlin(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed) {
    isf_raa_perlin_form(z, x, y, w, seed, ISF_NOISE_AUTO);
}

/* ---------------------------------------------------------------------------------------------- */
/* sparse convolution noise                                                                       */
/*
 * Positions are relative: a point p lies at offset t = p - floor(p) in its cell, and the impulses of
 * the cell `d` cells away at d + (their offset in their cell); distances never involve the size of
 * the coordinates (exact at planet scale, and defined for any finite p).
 */

/* three offsets of 21 bits from one 64-bit hash */
static inline void offsets21(uint64_t h, double off[3]) {
    off[0] = (double)((h >> 43) & 0x1FFFFF) * 0x1p-21;
    off[1] = (double)((h >> 22) & 0x1FFFFF) * 0x1p-21;
    off[2] = (double)((h >> 1) & 0x1FFFFF) * 0x1p-21;
}

static inline void sparse_impulses(int64_t i, int64_t j, int64_t k, int seed, double off[][3], double weight[]) {
    uint64_t h = noise_hash(i, j, k, seed ^ 0x2545F491);
    for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
        h = mix64(h);
        offsets21(h, off[m]);
        weight[m] = 2.0 * u01(mix64(h ^ 0xA0761D6478BD642Full)) - 1.0;
    }
}
void isf_sparse_impulses(int64_t i, int64_t j, int64_t k, int seed, double off[][3], double weight[]) {
    sparse_impulses(i, j, k, seed, off, weight);
}

/* The squared distance from the box [lo, hi] (of local coordinates) to the lattice cell [off, off + 1):
 * every point of the cell, an impulse or a feature point, lies at least this far from every point of the
 * box.  A loop skips a cell when this exceeds the squared distance it takes impulses within, by a margin
 * for the rounding of both (1e-9, relative), so that it skips nothing it would take: the same doubles. */
static inline double cell_gap2(const double lo[3], const double hi[3], const int off[3]) {
    double g2 = 0;
    for (int k = 0; k < 3; k++) {
        double e = off[k] + 1 <= lo[k] ? lo[k] - (off[k] + 1) : off[k] >= hi[k] ? off[k] - hi[k] : 0;
        g2 += e * e;
    }
    return g2;
}
#define GAP_MARGIN (1 + 1e-9)

/* The value at p (and its gradient), and *near = the sum of |w| over the impulses within `reach` >= 1
 * of p, in one pass over the cells that reach touches. */
/* (and its Hessian into hess, when not NULL: xx, yy, zz, xy, xz, yz; within SPARSE_HESS_ERR per entry) */
static double sparse_eval(const double p[3], int seed, double grad[3], double reach, double *near, double *hess) {
    double fl[3] = {floor(p[0]), floor(p[1]), floor(p[2])};
    double t[3] = {p[0] - fl[0], p[1] - fl[1], p[2] - fl[2]};
    int64_t L[3] = {lattice(fl[0]), lattice(fl[1]), lattice(fl[2])};
    int from[3], to[3];
    for (int c = 0; c < 3; c++) from[c] = (int)floor(t[c] - reach), to[c] = (int)floor(t[c] + reach);
    double n = 0, g[3] = {0, 0, 0}, h[6] = {0, 0, 0, 0, 0, 0}, wn = 0, reach2 = reach * reach * (1 + 1e-12) + 1e-12;
    /* (a cell none of whose impulses lies within 1 of p, nor within reach for *near, adds nothing) */
    double skip2 = (reach2 > 1 ? reach2 : 1) * GAP_MARGIN;
    for (int di = from[0]; di <= to[0]; di++)
        for (int dj = from[1]; dj <= to[1]; dj++)
            for (int dk = from[2]; dk <= to[2]; dk++) {
                const int dc[3] = {di, dj, dk};
                if (cell_gap2(t, t, dc) > skip2) continue;
                double q[ISF_SPARSE_IMPULSES][3], wt[ISF_SPARSE_IMPULSES];
                sparse_impulses(L[0] + di, L[1] + dj, L[2] + dk, seed, q, wt);
                const int off[3] = {di, dj, dk};
                for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
                    double d[3];
                    for (int c = 0; c < 3; c++) d[c] = t[c] - (off[c] + q[m][c]);
                    double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                    if (d2 < reach2) wn += fabs(wt[m]);
                    if (!(d2 < 1)) continue;
                    double s = 1 - d2;
                    n += wt[m] * (s * s * s);
                    double f = -6 * wt[m] * (s * s);
                    for (int c = 0; c < 3; c++) g[c] += f * d[c];
                    if (hess) { /* the kernel's Hessian: -6 s^2 I + 24 s d d^T */
                        double ws = 24 * wt[m] * s;
                        h[0] += f + ws * d[0] * d[0], h[1] += f + ws * d[1] * d[1], h[2] += f + ws * d[2] * d[2];
                        h[3] += ws * d[0] * d[1], h[4] += ws * d[0] * d[2], h[5] += ws * d[1] * d[2];
                    }
                }
            }
    if (hess)
        for (int c = 0; c < 6; c++) hess[c] = ISF_SPARSE_SCALE * h[c];
    if (grad)
        for (int c = 0; c < 3; c++) grad[c] = ISF_SPARSE_SCALE * g[c];
    if (near) *near = wn * (1 + 1e-12);
    return ISF_SPARSE_SCALE * n;
}

double isf_sparse(const double p[3], int seed, double grad[3]) {
    if (!finite3(p)) {
        if (grad) grad[0] = grad[1] = grad[2] = NAN;
        return NAN;
    }
    return sparse_eval(p, seed, grad, 1.0, NULL, NULL);
}

/* A region relative to its lowest cell: B = floor of its lower corner; the coordinates minus B (rAA)
 * and the box [lo, hi] minus B.  Candidate cells are then B + small integer offsets. */
typedef struct {
    double B[3];
    int64_t L[3];
    isf_raa x[3];
    double lo[3], hi[3];
} local_region;

static void localize(local_region *g, const isf_raa in[3], const double lo[3], const double hi[3]) {
    for (int k = 0; k < 3; k++) {
        g->B[k] = floor(lo[k]);
        g->L[k] = lattice(g->B[k]);
        minus_const(&g->x[k], &in[k], g->B[k]);
        /* the box of the local coordinates, from the rAA values themselves (rigorous) */
        range_of(&g->x[k], &g->lo[k], &g->hi[k]);
    }
}

/* The sum of |w| over the impulses within `reach` of the local box [lo, hi] of region g. */
static double sparse_weight_near(const local_region *g, const double lo[3], const double hi[3], double reach, int seed) {
    double s = 0;
    const double skip2 = (reach * reach * (1 + 1e-12) + 1e-12) * GAP_MARGIN; /* (a cell past reach) */
    for (int a = (int)floor(lo[0] - reach); a <= (int)floor(hi[0] + reach); a++)
        for (int b = (int)floor(lo[1] - reach); b <= (int)floor(hi[1] + reach); b++)
            for (int c = (int)floor(lo[2] - reach); c <= (int)floor(hi[2] + reach); c++) {
                const int off[3] = {a, b, c};
                if (cell_gap2(lo, hi, off) > skip2) continue;
                double q[ISF_SPARSE_IMPULSES][3], wt[ISF_SPARSE_IMPULSES];
                sparse_impulses(g->L[0] + a, g->L[1] + b, g->L[2] + c, seed, q, wt);
                for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
                    double d2 = 0;
                    for (int k = 0; k < 3; k++) {
                        double pos = off[k] + q[m][k];
                        double e = pos < lo[k] ? lo[k] - pos : pos > hi[k] ? pos - hi[k] : 0;
                        d2 += e * e;
                    }
                    if (d2 < reach * reach * (1 + 1e-12) + 1e-12) s += fabs(wt[m]);
                }
            }
    return s * (1 + 1e-12);
}

void isf_raa_sparse_form(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed, int form) {
    isf_raa in[3] = {*x, *y, *w};
    const double global = ISF_SPARSE_BOUND + POINT_ERR;
    if (!affine_ok(x) || !affine_ok(y) || !affine_ok(w)) {
        centred(z, 0.0, global);
        return;
    }
    double r = region_radius(in);
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) range_of(&in[k], &lo[k], &hi[k]);
    if (r >= 2 || huge_range(lo, hi)) {
        /* A large region: the proven bound over all of space (isf/noise.h).  (The sums below would
         * visit (2r)^3 cells.) */
        centred(z, 0.0, global);
        return;
    }
    /* The mean-value form below r = 0.2, the lattice form from there.  The lattice form is the
     * tighter from r ~ 0.02, but on r < 0.2 it costs five to ten times more (bench/noise_tightness):
     * fig. 7 renders fastest with the switch at 0.2 to 0.5 (2.3 s at 400 x 300, against 3.6 s at 0.03
     * and 2.8 s with the mean-value form throughout). */
    if (form == ISF_NOISE_AUTO) form = r < 0.2 ? ISF_NOISE_MEAN_VALUE : ISF_NOISE_LATTICE;
    local_region g;
    localize(&g, in, lo, hi);
    double c[3] = {x->c, y->c, w->c};
    if (form == ISF_NOISE_MEAN_VALUE) {
        /* the impulses that reach the region are within 1 of it, so within 1 + r of its centre */
        double near, gr[3], h[6];
        int so = isf__second_order() && second_order_helps(r);
        double v = sparse_eval(c, seed, gr, 1.0 + r, &near, so ? h : NULL);
        double e = 0.5 * ISF_SPARSE_SCALE * ISF_SPARSE_KERNEL_HESSIAN * near * r * r + 2 * POINT_ERR + 3 * GRAD_ERR * r;
        double vc = v, half = e;
        if (so) {
            /* to second order: the Hessian at the centre, and the kernel's third derivatives, |D3 k [d, d, d]|
             * <= ISF_SPARSE_KERNEL_THIRD |d|^3, for each impulse that reaches the region */
            const double none[3] = {0, 0, 0};
            double lo, hi;
            second_order_range(in, h, SPARSE_HESS_ERR, none, ISF_SPARSE_SCALE * ISF_SPARSE_KERNEL_THIRD * near, &lo, &hi);
            second_order_centre(v, e, lo, hi, 2 * POINT_ERR + 3 * GRAD_ERR * r, &vc, &half);
        }
        isf_raa mv, lip, gl, t;
        affine_around(&mv, in, vc, gr, half);
        /* and the Lipschitz form and the global range from the same sums, when narrower (as r grows):
         * the impulses within 1 of the region are within 1 + r of the centre */
        centred(&lip, v, ISF_SPARSE_SCALE * ISF_SPARSE_KERNEL_LIPSCHITZ * near * r + 2 * POINT_ERR);
        centred(&gl, 0.0, ISF_SPARSE_SCALE * near + POINT_ERR);
        narrower(&t, &mv, &lip);
        narrower(z, &t, &gl);
        return;
    }
    /* the global range over the region: every kernel value is in [0, 1] */
    double wsum = sparse_weight_near(&g, g.lo, g.hi, 1.0, seed);
    isf_raa gl;
    centred(&gl, 0.0, fmin(ISF_SPARSE_SCALE * wsum, ISF_SPARSE_BOUND) + POINT_ERR);
    if (form == ISF_NOISE_LATTICE) {
        isf_raa sum;
        isf_raa_const(&sum, 0.0);
        for (int a = (int)floor(g.lo[0] - 1); a <= (int)floor(g.hi[0] + 1); a++)
            for (int b = (int)floor(g.lo[1] - 1); b <= (int)floor(g.hi[1] + 1); b++)
                for (int cc = (int)floor(g.lo[2] - 1); cc <= (int)floor(g.hi[2] + 1); cc++) {
                    const int off[3] = {a, b, cc};
                    if (cell_gap2(g.lo, g.hi, off) > (1 + 1e-9) * GAP_MARGIN) continue;
                    double q[ISF_SPARSE_IMPULSES][3], wt[ISF_SPARSE_IMPULSES];
                    sparse_impulses(g.L[0] + a, g.L[1] + b, g.L[2] + cc, seed, q, wt);
                    for (int m = 0; m < ISF_SPARSE_IMPULSES; m++) {
                        /* an impulse 1 or more from the region's box contributes 0 everywhere in it */
                        double pos[3], d2 = 0, d2max = 0;
                        for (int k = 0; k < 3; k++) {
                            pos[k] = off[k] + q[m][k];
                            double e = pos[k] < g.lo[k] ? g.lo[k] - pos[k] : pos[k] > g.hi[k] ? pos[k] - g.hi[k] : 0;
                            double f = fmax(fabs(g.lo[k] - pos[k]), fabs(g.hi[k] - pos[k]));
                            d2 += e * e;
                            d2max += f * f;
                        }
                        if (d2 >= 1 + 1e-9) continue;
                        /* The kernel decreases with d^2, and the box's squared distances to the impulse
                         * are [d2, d2max] (exact but for rounding, 4 ulps of d2 <= 1): the interval of
                         * this term.  On regions not much smaller than the kernel it is narrower than
                         * the affine term below, which keeps the shared symbols (so that the terms'
                         * slopes cancel in the sum): the interval is taken when it is less than half as
                         * wide, and alone on large regions (the affine terms cost ten times more, and
                         * are wider there). */
                        double kmax = 1 - d2 * (1 - 8 * U), kmin = 1 - d2max * (1 + 8 * U);
                        /* (the cube's error: relative, plus 3 s^2 times the subtraction's, <= 3 U) */
                        kmax = kmax >= 1 ? 1 : kmax * kmax * kmax * (1 + 8 * U) + 4 * U;
                        kmin = kmin <= 0 ? 0 : fmax(0.0, kmin * kmin * kmin * (1 - 8 * U) - 4 * U);
                        isf_raa ivt;
                        if (wt[m] >= 0) interval(&ivt, wt[m] * kmin, wt[m] * kmax);
                        else interval(&ivt, wt[m] * kmax, wt[m] * kmin);
                        isf_raa acc;
                        if (r >= 0.2) {
                            add_rule(&acc, &sum, &ivt);
                            sum = acc;
                            continue;
                        }
                        isf_raa s2, dd[3], sq[3], t1, one, s, k3, term;
                        for (int k = 0; k < 3; k++) {
                            minus_const(&dd[k], &g.x[k], pos[k]);
                            isf_raa_square(&sq[k], &dd[k]);
                        }
                        add_rule(&t1, &sq[0], &sq[1]);
                        add_rule(&s2, &t1, &sq[2]);
                        isf_raa_const(&one, 1.0);
                        sub_rule(&s, &one, &s2);
                        /* the kernel max(0, 1 - d^2)^3 */
                        double slo, shi;
                        range_of(&s, &slo, &shi);
                        if (shi <= 0) continue;
                        if (slo < 0) {
                            isf_raa zero, positive;
                            isf_raa_const(&zero, 0.0);
                            isf_raa_max(&positive, &s, &zero);
                            s = positive;
                        }
                        isf_raa_powi(&k3, &s, 3);
                        scale_rule(&term, &k3, wt[m]);
                        if (2 * rad(&ivt) < rad(&term)) term = ivt;
                        add_rule(&acc, &sum, &term);
                        sum = acc;
                    }
                }
        isf_raa lat;
        scale_rule(&lat, &sum, ISF_SPARSE_SCALE);
        widen_k(&lat, POINT_ERR);
        narrower(z, &lat, &gl);
        return;
    }
    double near;
    double v = sparse_eval(c, seed, NULL, 1.0 + r, &near, NULL);
    isf_raa lip;
    centred(&lip, v, ISF_SPARSE_SCALE * ISF_SPARSE_KERNEL_LIPSCHITZ * near * r + 2 * POINT_ERR);
    narrower(z, &lip, &gl);
}

void isf_raa_sparse(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed) {
    isf_raa_sparse_form(z, x, y, w, seed, ISF_NOISE_AUTO);
}

/* ---------------------------------------------------------------------------------------------- */
/* cellular noise                                                                                 */

static inline void worley_point(int64_t i, int64_t j, int64_t k, int seed, double off[3]) {
    offsets21(noise_hash(i, j, k, seed ^ 0x7F4A7C15), off);
}
void isf_worley_point(int64_t i, int64_t j, int64_t k, int seed, double off[3]) { worley_point(i, j, k, seed, off); }

/* The feature points nearest to p, exactly: the squared distance *d1 to the nearest and e1, the vector
 * from it to p; with want >= 2 also *d2 and e2 of the second nearest; with want = 3 also *d3lb, a lower
 * bound of the squared distance to every other point (the third nearest found, or the squared radius of
 * the block searched, whichever is smaller).  (What want does not ask for is left unspecified.)
 * The search runs over blocks of cells around p's, of radius 1, 2 and 3: every point outside the block
 * of radius R is at least R from p, and the 7x7x7 block guarantees 3 > sqrt 6 >= F2.  The centre cell
 * comes first, and a cell that cannot hold a point nearer than the want-th nearest found so far is not
 * hashed (every point of cell d lies at least its gap from p along each axis), which changes nothing
 * found: its points would not have been taken. */
static void worley_search(const double p[3], int seed, int want, double *d1, double *d2, double e1[3], double e2[3],
                          double *d3lb) {
    double fl[3] = {floor(p[0]), floor(p[1]), floor(p[2])};
    double t[3] = {p[0] - fl[0], p[1] - fl[1], p[2] - fl[2]};
    int64_t L[3] = {lattice(fl[0]), lattice(fl[1]), lattice(fl[2])};
    *d1 = *d2 = INFINITY;
    double d3 = INFINITY;
#define WORLEY_TAKE(di, dj, dk)                                                                       \
    do {                                                                                              \
        double q[3];                                                                                  \
        worley_point(L[0] + (di), L[1] + (dj), L[2] + (dk), seed, q);                                 \
        double e[3] = {t[0] - ((di) + q[0]), t[1] - ((dj) + q[1]), t[2] - ((dk) + q[2])};             \
        double dd = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];                                          \
        if (dd < *d1) {                                                                               \
            d3 = *d2;                                                                                 \
            *d2 = *d1;                                                                                \
            memcpy(e2, e1, 3 * sizeof(double));                                                      \
            *d1 = dd;                                                                                 \
            memcpy(e1, e, 3 * sizeof(double));                                                        \
        } else if (dd < *d2) {                                                                        \
            d3 = *d2;                                                                                 \
            *d2 = dd;                                                                                 \
            memcpy(e2, e, 3 * sizeof(double));                                                        \
        } else if (dd < d3) {                                                                         \
            d3 = dd;                                                                                  \
        }                                                                                             \
    } while (0)
    /* (with room for the rounding of the gaps and of the distances) */
#define WORLEY_THRESHOLD() ((want == 1 ? *d1 : want == 2 ? *d2 : d3) * (1 + 1e-9))
    /* The block of radius 1, each axis's offsets in the order of their gaps (0, the nearer side, the
     * farther), so that the cells come nearly in the order of their gaps and each loop stops at the
     * first gap beyond the threshold (the later ones are larger). */
    int off[3][3];
    double gap[3][3];
    for (int k = 0; k < 3; k++) {
        int near = t[k] < 0.5 ? -1 : 1;
        double gn = near < 0 ? t[k] : 1 - t[k], gf = near < 0 ? 1 - t[k] : t[k];
        off[k][0] = 0, off[k][1] = near, off[k][2] = -near;
        gap[k][0] = 0, gap[k][1] = gn * gn, gap[k][2] = gf * gf;
    }
    for (int a = 0; a < 3 && gap[0][a] <= WORLEY_THRESHOLD(); a++)
        for (int b = 0; b < 3 && gap[0][a] + gap[1][b] <= WORLEY_THRESHOLD(); b++)
            for (int c = 0; c < 3 && gap[0][a] + gap[1][b] + gap[2][c] <= WORLEY_THRESHOLD(); c++)
                WORLEY_TAKE(off[0][a], off[1][b], off[2][c]);
    /* then the blocks of radius 2 and 3, cell by cell, where the one found does not suffice; every
     * point outside the block of radius R is at least R from p */
    int done_radius = 1;
    for (int radius = 2; radius <= 3 && !((want == 1 ? *d1 : *d2) <= (double)(radius - 1) * (radius - 1)); radius++) {
        for (int di = -radius; di <= radius; di++)
            for (int dj = -radius; dj <= radius; dj++)
                for (int dk = -radius; dk <= radius; dk++) {
                    int m = abs(di) > abs(dj) ? abs(di) : abs(dj);
                    if (abs(dk) > m) m = abs(dk);
                    if (m < radius) continue; /* searched already */
                    const int d[3] = {di, dj, dk};
                    if (cell_gap2(t, t, d) <= WORLEY_THRESHOLD()) WORLEY_TAKE(di, dj, dk);
                }
        done_radius = radius;
    }
#undef WORLEY_TAKE
#undef WORLEY_THRESHOLD
    double outside = (double)done_radius * done_radius;
    if (d3lb) *d3lb = d3 < outside ? d3 : outside;
}

static void worley_nearest(const double p[3], int seed, int which, double *d1, double *d2, double e1[3], double e2[3]) {
    worley_search(p, seed, which == ISF_WORLEY_F1 ? 1 : 2, d1, d2, e1, e2, NULL);
}

double isf_worley(const double p[3], int which, int seed, double grad[3]) {
    if (!finite3(p)) {
        if (grad) grad[0] = grad[1] = grad[2] = NAN;
        return NAN;
    }
    double d1, d2, e1[3] = {0, 0, 0}, e2[3] = {0, 0, 0};
    worley_nearest(p, seed, which, &d1, &d2, e1, e2);
    double f1 = sqrt(d1);
    if (which == ISF_WORLEY_F1) {
        if (grad)
            for (int k = 0; k < 3; k++) grad[k] = f1 > 0 ? e1[k] / f1 : 0;
        return f1;
    }
    double f2 = sqrt(d2);
    if (grad) {
        for (int k = 0; k < 3; k++) {
            double g1 = f1 > 0 ? e1[k] / f1 : 0, g2 = f2 > 0 ? e2[k] / f2 : 0;
            grad[k] = which == ISF_WORLEY_F2 ? g2 : g2 - g1;
        }
    }
    return which == ISF_WORLEY_F2 ? f2 : f2 - f1;
}

static double worley_bound(int which);

/* The interval form: over the local box [lo, hi] of region g, every distance to a feature point lies
 * between its distances to the box's nearest and farthest points; F1 and F2 are the smallest and
 * second smallest distance, nondecreasing in each, so they lie between the smallest (second smallest)
 * lower bound and the smallest (second smallest) upper bound.  Points beyond `reach` from the box
 * are never among the nearest two (reach >= F2 anywhere in the region). */
static void worley_interval(isf_raa *z, const local_region *g, double reach, int which, int seed) {
    double lo1 = INFINITY, lo2 = INFINITY, hi1 = INFINITY, hi2 = INFINITY;
    for (int a = (int)floor(g->lo[0] - reach); a <= (int)floor(g->hi[0] + reach); a++)
        for (int b = (int)floor(g->lo[1] - reach); b <= (int)floor(g->hi[1] + reach); b++)
            for (int cc = (int)floor(g->lo[2] - reach); cc <= (int)floor(g->hi[2] + reach); cc++) {
                double q[3];
                worley_point(g->L[0] + a, g->L[1] + b, g->L[2] + cc, seed, q);
                const double pos[3] = {a + q[0], b + q[1], cc + q[2]};
                double n2 = 0, f2 = 0;
                for (int k = 0; k < 3; k++) {
                    double e = pos[k] < g->lo[k] ? g->lo[k] - pos[k] : pos[k] > g->hi[k] ? pos[k] - g->hi[k] : 0;
                    double f = fmax(fabs(g->lo[k] - pos[k]), fabs(g->hi[k] - pos[k]));
                    n2 += e * e;
                    f2 += f * f;
                }
                if (n2 > reach * reach) continue;
                /* (rounding: each squared distance within 5 ulps, the square root within 3 more) */
                double dn = sqrt(n2) * (1 - 8 * U), df = up(sqrt(f2) * (1 + 8 * U));
                if (dn < lo1) lo2 = lo1, lo1 = dn;
                else if (dn < lo2) lo2 = dn;
                if (df < hi1) hi2 = hi1, hi1 = df;
                else if (df < hi2) hi2 = df;
            }
    double l, h;
    if (which == ISF_WORLEY_F1) l = lo1, h = hi1;
    else if (which == ISF_WORLEY_F2) l = lo2, h = hi2;
    else l = fmax(0.0, lo2 - hi1), h = hi2 - lo1;
    if (!(h < INFINITY)) { /* cannot happen: the centre's nearest two are within reach */
        interval(z, -POINT_ERR, worley_bound(which) + POINT_ERR);
        return;
    }
    interval(z, l - POINT_ERR, h + POINT_ERR);
}

static double worley_bound(int which) { return which == ISF_WORLEY_F1 ? ISF_WORLEY_F1_BOUND : ISF_WORLEY_F2_BOUND; }

void isf_raa_worley_form(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int which, int seed, int form) {
    isf_raa in[3] = {*x, *y, *w};
    double B = worley_bound(which);
    isf_raa gl;
    interval(&gl, -POINT_ERR, B + POINT_ERR);
    if (!affine_ok(x) || !affine_ok(y) || !affine_ok(w)) {
        *z = gl;
        return;
    }
    double r = region_radius(in);
    double lo[3], hi[3];
    for (int k = 0; k < 3; k++) range_of(&in[k], &lo[k], &hi[k]);
    double c[3] = {x->c, y->c, w->c};
    const int automatic = form == ISF_NOISE_AUTO;
    if (form == ISF_NOISE_AUTO) form = r < 1.0 ? ISF_NOISE_MEAN_VALUE : ISF_NOISE_LIPSCHITZ;
    if (r >= 2 || huge_range(lo, hi)) form = ISF_NOISE_LIPSCHITZ; /* the candidates would be (2r)^3 */
    if (form == ISF_NOISE_MEAN_VALUE) {
        /* Away from the creases the nearest two points stay the nearest two over the whole region: all
         * distances are 1-Lipschitz, so when F2 - F1 > 2r (and the third nearest is more than 2r behind
         * F2, for F2) the feature point of F1 (F2) is the same everywhere in it, and F1 (F2) is the
         * distance d to one point, smooth where d > 0: d(c) + grad d(c) . (p - c) +- r^2 / (2 (d(c) - r))
         * (the Hessian of a distance is at most 1/d).  At a crease: the lattice form. */
        double d1, d2, d3 = 0, e1[3], e2[3];
        /* (F1 needs the nearest two; F2 and F2 - F1 also the third) */
        worley_search(c, seed, which == ISF_WORLEY_F1 ? 2 : 3, &d1, &d2, e1, e2, which == ISF_WORLEY_F1 ? NULL : &d3);
        double f1 = sqrt(d1), f2 = sqrt(d2), f3 = sqrt(d3);
        double gap = 2 * r * (1 + 1e-9) + 4 * POINT_ERR;
        int ok1 = f2 - f1 > gap && f1 > 2 * r, ok2 = ok1 && f3 - f2 > gap;
        if ((which == ISF_WORLEY_F1 && ok1) || (which != ISF_WORLEY_F1 && ok2)) {
            double g1[3], g2[3], g[3];
            for (int k = 0; k < 3; k++) g1[k] = e1[k] / f1, g2[k] = e2[k] / f2;
            double c1 = 0.5 * r * r / (f1 - r), c2 = 0.5 * r * r / (f2 - r);
            double v, e;
            if (which == ISF_WORLEY_F1) {
                v = f1, e = c1;
                memcpy(g, g1, sizeof g);
            } else if (which == ISF_WORLEY_F2) {
                v = f2, e = c2;
                memcpy(g, g2, sizeof g);
            } else {
                v = f2 - f1, e = c1 + c2;
                for (int k = 0; k < 3; k++) g[k] = g2[k] - g1[k];
            }
            e = up(e) + 2 * POINT_ERR + 3 * GRAD_ERR * r;
            isf_raa mv;
            affine_around(&mv, in, v, g, e);
            narrower(z, &mv, &gl);
            return;
        }
        /* a crease: the lattice form shows it (its ranges are wider there, as they should be), but on
         * larger cells it costs too many candidates for what it gains over the Lipschitz form */
        form = r < 0.05 ? ISF_NOISE_LATTICE : ISF_NOISE_LIPSCHITZ;
    }
    if (form == ISF_NOISE_LATTICE) {
        /* The distances to every feature point that can be among the nearest two anywhere in the
         * region, in rAA; then their minimum and second minimum.  F2 <= F2(c) + r over the region
         * (1-Lipschitz), so a point farther than that from the region's box never matters. */
        local_region g;
        localize(&g, in, lo, hi);
        double d1, d2, e1[3], e2[3];
        worley_nearest(c, seed, which, &d1, &d2, e1, e2);
        double reach = (which == ISF_WORLEY_F1 ? sqrt(d1) : sqrt(d2)) + r;
        reach = up(reach) + 1e-9;
        isf_raa m1, m2;
        int count = 0;
        for (int a = (int)floor(g.lo[0] - reach); a <= (int)floor(g.hi[0] + reach); a++)
            for (int b = (int)floor(g.lo[1] - reach); b <= (int)floor(g.hi[1] + reach); b++)
                for (int cc = (int)floor(g.lo[2] - reach); cc <= (int)floor(g.hi[2] + reach); cc++) {
                    double q[3], pos[3];
                    worley_point(g.L[0] + a, g.L[1] + b, g.L[2] + cc, seed, q);
                    pos[0] = a + q[0], pos[1] = b + q[1], pos[2] = cc + q[2];
                    double bd2 = 0;
                    for (int k = 0; k < 3; k++) {
                        double e = pos[k] < g.lo[k] ? g.lo[k] - pos[k] : pos[k] > g.hi[k] ? pos[k] - g.hi[k] : 0;
                        bd2 += e * e;
                    }
                    if (bd2 > reach * reach) continue;
                    isf_raa dd[3], sq[3], s1, s2, dist;
                    for (int k = 0; k < 3; k++) {
                        minus_const(&dd[k], &g.x[k], pos[k]);
                        isf_raa_square(&sq[k], &dd[k]);
                    }
                    add_rule(&s1, &sq[0], &sq[1]);
                    add_rule(&s2, &s1, &sq[2]);
                    isf_raa_sqrt(&dist, &s2);
                    if (count == 0) {
                        m1 = dist;
                    } else if (count == 1) {
                        isf_raa lo2, hi2;
                        isf_raa_min(&lo2, &m1, &dist);
                        isf_raa_max(&hi2, &m1, &dist);
                        m1 = lo2, m2 = hi2;
                    } else {
                        /* m2' = min(m2, max(m1, d)), m1' = min(m1, d): exact identities for reals */
                        isf_raa mx, n2, n1;
                        isf_raa_max(&mx, &m1, &dist);
                        isf_raa_min(&n2, &m2, &mx);
                        isf_raa_min(&n1, &m1, &dist);
                        m1 = n1, m2 = n2;
                    }
                    count++;
                }
        isf_raa lat;
        if (count == 0 || (count == 1 && which != ISF_WORLEY_F1)) {
            lat = gl; /* cannot happen: the centre's nearest (two) are candidates */
        } else if (which == ISF_WORLEY_F1) {
            lat = m1;
        } else if (which == ISF_WORLEY_F2) {
            lat = m2;
        } else {
            sub_rule(&lat, &m2, &m1);
        }
        widen_k(&lat, POINT_ERR);
        narrower(z, &lat, &gl);
        return;
    }
    double d1, d2, e1[3], e2[3];
    worley_nearest(c, seed, which, &d1, &d2, e1, e2);
    double f1 = sqrt(d1), f2 = sqrt(d2);
    double v = which == ISF_WORLEY_F1 ? f1 : which == ISF_WORLEY_F2 ? f2 : f2 - f1;
    isf_raa lip, t;
    centred(&lip, v, (which == ISF_WORLEY_F2F1 ? 2 : 1) * r + 2 * POINT_ERR);
    narrower(&t, &lip, &gl);
    if (!automatic || which != ISF_WORLEY_F2F1 || r >= 1 || huge_range(lo, hi)) {
        *z = t;
        return;
    }
    /* For F2 - F1 (Lipschitz constant 2) the rules add the interval form, when narrower: on regions
     * near the feature size it is up to 2 times narrower (bench/noise_tightness).  For F1 and F2 it
     * gains 15-20% at r ~ 0.3, but fig. 8 renders 7% slower with it: not used.  Not from r = 1: the
     * search would visit 500 cells or more for a few per cent. */
    local_region g;
    localize(&g, in, lo, hi);
    isf_raa iv;
    worley_interval(&iv, &g, up(f2 + r) + 1e-9, which, seed);
    narrower(z, &t, &iv);
}

void isf_raa_worley(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int which, int seed) {
    isf_raa_worley_form(z, x, y, w, which, seed, ISF_NOISE_AUTO);
}

/* ---------------------------------------------------------------------------------------------- */
/* fractal sums                                                                                   */

static atomic_uint_fast64_t evaluated_octaves, skipped_octaves;
static atomic_int skipping = 1;

void isf_noise_set_octave_skipping(int on) { atomic_store(&skipping, on != 0); }

static atomic_int second_order = 1;
void isf_noise_set_refinement(int on) { atomic_store(&second_order, on != 0); }
int isf__second_order(void) { return atomic_load_explicit(&second_order, memory_order_relaxed); }

void isf_noise_counters(uint64_t *evaluated, uint64_t *skipped) {
    *evaluated = atomic_load_explicit(&evaluated_octaves, memory_order_relaxed);
    *skipped = atomic_load_explicit(&skipped_octaves, memory_order_relaxed);
}
void isf_noise_counters_reset(void) {
    atomic_store(&evaluated_octaves, 0);
    atomic_store(&skipped_octaves, 0);
}

/* The mean of an octave's term (what a dropped octave adds, per unit of amplitude). */
static double term_mean(int kind) {
    return kind == ISF_FRACTAL_TURBULENCE ? ISF_PERLIN_MEAN_ABS : kind == ISF_FRACTAL_RIDGED ? ISF_PERLIN_MEAN_RIDGED : 0.0;
}

/* The cut of an octave of frequency freq (>= 0, isfc's lowering checks the lacunarity and the gain) at
 * the footprint F: dropped where freq * F > 1.  freq * F is monotone in F (rounding is monotone), so
 * over [flo, fhi] the octave is kept everywhere when it is kept at both ends, and dropped everywhere
 * when it is dropped at both ends.  (A NaN product keeps: the point function keeps where F is NaN, or
 * where 0 * inf; an end of the range at which the product is NaN is an end where the other test fails.) */
static inline int lod_dropped(double freq, double F) { return freq * F > 1; }
static inline int lod_keeps(double freq, double flo, double fhi) { return !lod_dropped(freq, flo) & !lod_dropped(freq, fhi); }
static inline int lod_drops(double freq, double flo, double fhi) { return lod_dropped(freq, flo) & lod_dropped(freq, fhi); }

double isf_lod_depth(const double p[3], const double g[4], double s) {
    if (g[0] == 0 && g[1] == 0 && g[2] == 0 && g[3] == 0) return 0.0;
    return s * (((p[0] * g[0] + p[1] * g[1]) + p[2] * g[2]) - g[3]);
}
void isf_raa_lod_depth(isf_raa *z, const isf_raa xyz[3], const double g[4], double s) {
    if (g[0] == 0 && g[1] == 0 && g[2] == 0 && g[3] == 0) { /* (no level of detail: 0, whatever p) */
        isf_raa_const(z, 0.0);
        return;
    }
    isf_raa c[3], t[3], a, b, k, d;
    for (int i = 0; i < 3; i++) {
        isf_raa_var(&c[i], &xyz[i]);
        isf_raa_scale(&t[i], &c[i], g[i]);
    }
    isf_raa_add(&a, &t[0], &t[1]);
    isf_raa_add(&b, &a, &t[2]);
    isf_raa_const(&k, g[3]);
    isf_raa_sub(&d, &b, &k);
    isf_raa_scale(z, &d, s);
}

void isf_fractal_lod_cut(double flo, double fhi, int octaves, double lacunarity, int *kept, int *dropped) {
    double freq = 1;
    int k = 0, d = 0, prefix = 1;
    for (int i = 0; i < octaves; i++) {
        prefix &= lod_keeps(freq, flo, fhi);
        k += prefix;
        d += lod_drops(freq, flo, fhi);
        freq *= lacunarity;
    }
    *kept = k;
    *dropped = d;
}
double isf__lod_top_frequency(int octaves, double lacunarity) {
    double freq = 1, top = 1;
    for (int i = 1; i < octaves; i++) {
        freq *= lacunarity;
        top = freq > top ? freq : top;
    }
    return top;
}
/* (a NaN end: not known) */
int isf__lod_keeps_all(double top, double flo, double fhi) { return (flo <= fhi) & lod_keeps(top, flo, fhi); }
int isf__lod_prefix(double flo, double fhi, int octaves, double lacunarity) {
    double freq = 1;
    int i = 0;
    for (; i < octaves && lod_keeps(freq, flo, fhi); i++) freq *= lacunarity;
    return i;
}

/* From this many octaves on, the point function evaluates them ISF_LANES at a time, side by side
 * (isf__perlin_points: the same doubles); below, one by one. */
#define FRACTAL_POINT_LANES_FROM 3

/* (cut 0: no octave is dropped, whatever F) */
ALWAYS_INLINE double fractal_point(const double p[3], double F, int cut, int kind, int octaves, double lacunarity,
                                   double gain, int seed, double grad[3]) {
    double sum = 0, g[3] = {0, 0, 0}, dropped = 0;
    double amp = 1, freq = 1;
    /* the octaves' noise, a batch at a time: the octaves from `first` on, their values nv and gradients ng */
    int lanes = octaves >= FRACTAL_POINT_LANES_FROM, first = 0, nb = 0;
    double nq[3][ISF_LANES], nv[ISF_LANES], ng[3][ISF_LANES];
    for (int i = 0; i < octaves; i++) {
        if (cut && lod_dropped(freq, F)) {
            dropped += amp;
            amp *= gain;
            freq *= lacunarity;
            continue;
        }
        double gi[3], n;
        if (lanes) {
            if (i >= first + nb) {
                /* the next batch: this octave and the kept ones after it, up to the first the cut drops,
                 * with their frequencies as this loop makes them */
                int seeds[ISF_LANES];
                double fr = freq;
                first = i, nb = 0;
                while (nb < ISF_LANES && i + nb < octaves && !(cut && nb > 0 && lod_dropped(fr, F))) {
                    for (int k = 0; k < 3; k++) nq[k][nb] = p[k] * fr;
                    seeds[nb] = seed + i + nb;
                    fr *= lacunarity;
                    nb++;
                }
                isf__perlin_points(nb, (const double (*)[ISF_LANES])nq, seeds, nv, grad ? ng : NULL);
            }
            n = nv[i - first];
            if (grad)
                for (int k = 0; k < 3; k++) gi[k] = ng[k][i - first];
        } else {
            double q[3] = {p[0] * freq, p[1] * freq, p[2] * freq};
            n = isf_perlin(q, seed + i, grad ? gi : NULL);
        }
        double term, dterm = 1;
        switch (kind) {
        case ISF_FRACTAL_TURBULENCE:
            term = fabs(n);
            dterm = n < 0 ? -1 : 1;
            break;
        case ISF_FRACTAL_RIDGED: {
            double r = 1 - fabs(n);
            term = r * r;
            dterm = -2 * r * (n < 0 ? -1 : 1);
            break;
        }
        default: term = n;
        }
        sum += amp * term;
        if (grad)
            for (int k = 0; k < 3; k++) g[k] += (amp * freq * dterm) * gi[k];
        amp *= gain;
        freq *= lacunarity;
    }
    if (grad)
        for (int k = 0; k < 3; k++) grad[k] = g[k];
    if (dropped > 0 && kind != ISF_FRACTAL_FBM) sum += term_mean(kind) * dropped;
    return sum;
}

/* The sum without a cut; the value kernels' fBm, the commonest call, takes the loop made for it (no test
 * of the kind or the gradient in it). */
ALWAYS_INLINE double fractal_uncut(const double p[3], int kind, int octaves, double lacunarity, double gain, int seed,
                                   double grad[3]) {
    if (!grad && kind == ISF_FRACTAL_FBM) return fractal_point(p, 0, 0, ISF_FRACTAL_FBM, octaves, lacunarity, gain, seed, NULL);
    return fractal_point(p, 0, 0, kind, octaves, lacunarity, gain, seed, grad);
}
double isf_fractal(const double p[3], int kind, int octaves, double lacunarity, double gain, int seed, double grad[3]) {
    return fractal_uncut(p, kind, octaves, lacunarity, gain, seed, grad);
}
/* (F = 0 or NaN: none dropped, isf_fractal's doubles) */
double isf_fractal_lod(const double p[3], double F, int kind, int octaves, double lacunarity, double gain, int seed,
                       double grad[3]) {
    if (F == 0 || F != F) return fractal_uncut(p, kind, octaves, lacunarity, gain, seed, grad);
    return fractal_point(p, F, 1, kind, octaves, lacunarity, gain, seed, grad);
}

/* The range of one octave's term where nothing better than the global bound is known. */
static void term_bound(int kind, double *lo, double *hi) {
    double B = ISF_PERLIN_BOUND + POINT_ERR;
    if (kind == ISF_FRACTAL_FBM) *lo = -B, *hi = B;
    else if (kind == ISF_FRACTAL_TURBULENCE) *lo = 0, *hi = B;
    else *lo = 0, *hi = 1; /* (1 - |n|)^2 with |n| <= B < 2 */
}

static void fractal(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int kind, int octaves,
                    double lacunarity, double gain, int seed, int skip, double flo, double fhi) {
    isf_raa sum;
    isf_raa_const(&sum, 0.0);
    if (!affine_ok(x) || !affine_ok(y) || !affine_ok(w)) skip = 2; /* everything is a bound */
    isf_raa in[3] = {*x, *y, *w};
    double r = !affine_ok(x) || !affine_ok(y) || !affine_ok(w) ? INFINITY : region_radius(in);
    double amp = 1, freq = 1;
    int i = 0, so = isf__second_order();
    uint64_t done = 0;
    int cap = flo == 0 && fhi == 0 ? octaves : isf__lod_prefix(flo, fhi, octaves, lacunarity); /* (octaves: no cut) */
    for (; i < cap; i++) {
        if (skip == 2 || octave_stops(skip, r, freq, so)) break;
        isf_raa q[3], n, term, weighted, acc;
        for (int k = 0; k < 3; k++) scale_rule(&q[k], &in[k], freq);
        perlin_raa(&n, q, seed + i, ISF_NOISE_AUTO);
        if (kind == ISF_FRACTAL_TURBULENCE) {
            isf_raa_abs(&term, &n);
        } else if (kind == ISF_FRACTAL_RIDGED) {
            isf_raa a, one, d;
            isf_raa_abs(&a, &n);
            isf_raa_const(&one, 1.0);
            sub_rule(&d, &one, &a);
            isf_raa_square(&term, &d);
        } else {
            term = n;
        }
        scale_rule(&weighted, &term, amp);
        add_rule(&acc, &sum, &weighted);
        sum = acc;
        amp *= gain;
        freq *= lacunarity;
        done++;
    }
    if (i < octaves) isf__fractal_tail_lod(&sum, kind, i, octaves, amp, freq, lacunarity, gain, flo, fhi);
    isf__count_octaves(done, i < octaves ? (uint64_t)(octaves - i) : 0);
    *z = sum;
}

void isf__fractal_tail_lod(isf_raa *sum, int kind, int from, int octaves, double amp, double freq, double lacunarity,
                           double gain, double flo, double fhi) {
    /* the octaves from `from` on: those dropped over the whole range add their mean, the others (kept
     * but skipped, or kept somewhere and dropped elsewhere: their term or its mean, within the term's
     * bound) the bound */
    double bound = 0, dropped = 0, a = amp, f = freq;
    for (int j = from; j < octaves; j++) {
        if (lod_drops(f, flo, fhi)) dropped += a;
        else bound += a;
        a *= gain;
        f *= lacunarity;
    }
    if (!(dropped > 0)) { /* (no cut: the tail of the rule without one) */
        isf__fractal_tail(sum, kind, from, octaves, amp, gain);
        return;
    }
    double lo, hi, m = term_mean(kind), e = 1 + 4 * U * octaves;
    term_bound(kind, &lo, &hi);
    isf_raa t, acc;
    if (bound > 0) {
        bound = up(bound * e);
        interval(&t, lo * bound, hi * bound);
        add_rule(&acc, sum, &t);
        *sum = acc;
    }
    if (m != 0) { /* the point function's m * dropped, with the rounding of its sum of amplitudes */
        interval(&t, m * dropped / e * (1 - 0x1p-46) - DBL_MIN, up(m * dropped * e));
        add_rule(&acc, sum, &t);
        *sum = acc;
    }
}

void isf__fractal_tail(isf_raa *sum, int kind, int from, int octaves, double amp, double gain) {
    /* the tail: the same amplitudes as the point function's, summed with upward margins */
    double lo, hi, tail = 0;
    term_bound(kind, &lo, &hi);
    for (int j = from; j < octaves; j++) {
        tail += amp;
        amp *= gain;
    }
    tail = up(tail * (1 + 4 * U * octaves));
    isf_raa t, acc;
    interval(&t, lo * tail, hi * tail);
    add_rule(&acc, sum, &t);
    *sum = acc;
}
int isf__octave_skipping(void) { return atomic_load_explicit(&skipping, memory_order_relaxed); }
void isf__count_octaves(uint64_t evaluated, uint64_t skipped) {
    atomic_fetch_add_explicit(&skipped_octaves, skipped, memory_order_relaxed);
    atomic_fetch_add_explicit(&evaluated_octaves, evaluated, memory_order_relaxed);
}

void isf_raa_fractal(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int kind, int octaves,
                     double lacunarity, double gain, int seed) {
    fractal(z, x, y, w, kind, octaves, lacunarity, gain, seed, atomic_load_explicit(&skipping, memory_order_relaxed), 0, 0);
}

void isf_raa_fractal_lod(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, const isf_raa *f, int kind,
                         int octaves, double lacunarity, double gain, int seed) {
    double flo, fhi;
    lod_footprints(f, isf__lod_top_frequency(octaves, lacunarity), &flo, &fhi);
    fractal(z, x, y, w, kind, octaves, lacunarity, gain, seed, atomic_load_explicit(&skipping, memory_order_relaxed), flo,
            fhi);
}

void isf_raa_fractal_all(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int kind, int octaves,
                         double lacunarity, double gain, int seed) {
    fractal(z, x, y, w, kind, octaves, lacunarity, gain, seed, 0, 0, 0);
}
