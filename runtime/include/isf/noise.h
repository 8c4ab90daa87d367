/*
 * isf/noise.h: procedural noise in both arithmetics.
 *
 * Point functions return the value and write the gradient (when grad is not NULL); rAA functions
 * enclose the noise over the region spanned by three rAA coordinates, under the contract of
 * isf/raa.h (the exact value and the double the point function returns, for every point).
 *
 *   perlin     gradient noise, Perlin's improved noise (2002): his permutation and 12 gradients;
 *              0 on every lattice point; |n| <= ISF_PERLIN_BOUND.
 *   sparse     sparse convolution noise (Lewis 1989): ISF_SPARSE_IMPULSES impulses in each unit cell,
 *              at hashed positions with hashed weights in [-1, 1], convolved with the kernel
 *              (1 - d^2)^3 of radius 1, times ISF_SPARSE_SCALE.
 *   worley     cellular noise (Worley 1996): one feature point per unit cell at a hashed position;
 *              F1 and F2 the exact distances to the nearest and second nearest, and F2 - F1.
 *   fractal    sums of octaves of perlin: octave i is evaluated at p * lacunarity^i with seed
 *              seed + i and weighted by gain^i; fbm sums n, turbulence |n|, ridged (1 - |n|)^2.
 *
 * Everything is deterministic: fixed tables and integer hashes (splitmix64), the same on every
 * machine.  A seed selects another field.
 *
 * The rAA rules choose, by the size of the region against the noise's feature size: the mean-value
 * form (the value and gradient at the centre, plus a bound of the Hessian times r^2/2: keeps the
 * shared symbols, tight on small cells; for Perlin's and sparse noise near a tenth of the feature size
 * also the second-order form, the Hessian at the centre plus a bound of the third derivatives times
 * r^3/6), the lattice form (the noise's own formula evaluated in rAA
 * on each lattice cell the region touches, then joined: the tightest on cells near the feature size),
 * or the Lipschitz form (the centre value +- L r) and the global range, whichever is narrower, on large
 * cells.  A fractal sum stops at the first octave whose detail is finer than the region can resolve
 * (where only the global range is left) and adds the sum of the remaining octaves' amplitudes as one
 * bound: those octaves are not evaluated (isf_noise_counters counts them).
 */
#ifndef ISF_NOISE_H
#define ISF_NOISE_H

#include "isf/raa.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Proven bounds of improved noise over all of space (tests/property/noise_bounds_test.cpp proves each
 * by interval branch and bound over every choice of corner gradients): |n| <= BOUND, |grad n| (2-norm)
 * <= LIPSCHITZ, the 2-norm of the Hessian <= HESSIAN. */
#define ISF_PERLIN_BOUND 1.07     /* attained: 1.0363 */
#define ISF_PERLIN_LIPSCHITZ 6.6  /* sqrt 3 times the bound of one component, 3.76 (attained: 3.75) */
#define ISF_PERLIN_HESSIAN 36.0   /* the Frobenius norm of the bounds of the entries, 12.6 and 10.9 */
/* and of the third derivatives (the second-order form's remainder): |d3n/dxi3| <= III, |d3n/dxi2 dxj| <= IIJ,
 * |d3n/dx dy dz| <= IJK (the noise is C2 everywhere, a polynomial inside each lattice cell) */
#define ISF_PERLIN_THIRD_III 152.0 /* attained: 150.1 */
#define ISF_PERLIN_THIRD_IIJ 44.0  /* attained: 43.3 */
#define ISF_PERLIN_THIRD_IJK 28.0  /* attained: 27.6 */

#define ISF_SPARSE_IMPULSES 3
#define ISF_SPARSE_SCALE 0.5
/* the kernel k(p) = (1 - |p - q|^2)^3 for |p - q| < 1: |k| <= 1, |grad k| <= 6 d (1 - d^2)^2 <= 1.7173
 * (at d = 1/sqrt 5), the Hessian's eigenvalues 6 (1 - s)^2 and (1 - s)(30 s - 6): at most 6 */
#define ISF_SPARSE_KERNEL_LIPSCHITZ 1.7174
#define ISF_SPARSE_KERNEL_HESSIAN 6.0
/* and its third directional derivatives: with x = p - q, s = 1 - |x|^2, D3 k [d, d, d] = -48 (x . d)^3 + 72 s
 * (x . d) |d|^2, so |D3 k [d, d, d]| <= (72 |x| - 24 |x|^3) |d|^3 <= 48 |d|^3 (attained at |x| = 1) */
#define ISF_SPARSE_KERNEL_THIRD 48.0
/* |sparse| <= SCALE * IMPULSES * S, where S bounds the sum of the kernel's largest values over the
 * cells near any point, sum over cells C of (1 - dist(p, C)^2)^3 (impulses anywhere in their cells):
 * 8, at the lattice points (proven by interval branch and bound in tests/property/noise_bounds_test) */
#define ISF_SPARSE_BOUND 12.02

/* F1 <= sqrt 3 (the point of p's own cell), F2 <= sqrt 6 (the point of a face neighbour) */
#define ISF_WORLEY_F1_BOUND 1.7321
#define ISF_WORLEY_F2_BOUND 2.4495

enum { ISF_FRACTAL_FBM = 0, ISF_FRACTAL_TURBULENCE = 1, ISF_FRACTAL_RIDGED = 2 };
enum { ISF_WORLEY_F1 = 0, ISF_WORLEY_F2 = 1, ISF_WORLEY_F2F1 = 2 };

/* ---- point (value, and the gradient when grad is not NULL) ---- */
double isf_perlin(const double p[3], int seed, double grad[3]);
double isf_sparse(const double p[3], int seed, double grad[3]);
double isf_worley(const double p[3], int which, int seed, double grad[3]);
double isf_fractal(const double p[3], int kind, int octaves, double lacunarity, double gain, int seed, double grad[3]);
/* isf_perlin (the same value and gradient, both required) with its Hessian into hess: xx, yy, zz, xy, xz, yz. */
double isf_perlin_hessian(const double p[3], int seed, double grad[3], double hess[6]);

/* ---- level of detail (docs/renderer.md, "Level of detail") ----
 * The fractal sums with a cut: F is the footprint in the noise's own units (isfc passes E pixel
 * footprints at the point's depth times the stretch of the noise's coordinates, or 0: no cut).  Octave i
 * (frequency lacunarity^i, by repeated multiplication) is kept where !(frequency * F > 1), its wavelength
 * at least the footprint; the others are dropped, and their amplitudes times the term's mean are added
 * instead (fbm 0; turbulence ISF_PERLIN_MEAN_ABS; ridged ISF_PERLIN_MEAN_RIDGED).  With nothing dropped
 * (F = 0 among others) the doubles are isf_fractal's and isf_raa_fractal's, bit for bit.  The gradient
 * is that of the kept octaves (the cut is piecewise constant in F). */
#define ISF_PERLIN_MEAN_ABS 0.2204    /* the mean of |perlin| over space (tests/property/noise_test) */
#define ISF_PERLIN_MEAN_RIDGED 0.6323 /* the mean of (1 - |perlin|)^2 */
double isf_fractal_lod(const double p[3], double F, int kind, int octaves, double lacunarity, double gain, int seed,
                       double grad[3]);
/* The rAA form: every value of the point function over the region (the coordinates x, y, w and the
 * footprint f together).  Octaves kept over all of f's range are evaluated as isf_raa_fractal does
 * (skipping included); those dropped over all of it add their mean; the rest add their term's bound. */
void isf_raa_fractal_lod(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, const isf_raa *f, int kind,
                         int octaves, double lacunarity, double gain, int seed);
/* The footprint input of a level of detail: s (((p[0] g[0] + p[1] g[1]) + p[2] g[2]) - g[3]), g the four
 * params of isf_kernels.lod (E pixel footprints at p's depth), s a constant stretch; 0 where g is 0 (no
 * level of detail).  Its rAA form over the region of the coordinates xyz (the scale, add and sub rules
 * in that order), and its batch form. */
double isf_lod_depth(const double p[3], const double g[4], double s);
void isf_raa_lod_depth(isf_raa *z, const isf_raa xyz[3], const double g[4], double s);
void isf_raa_lod_depth_n(int n, isf_raa_lanes *z, const isf_raa_lanes xyz[3], const double g[4], double s);
/* The cut over a range of footprints [flo, fhi]: *kept the octaves kept over all of it (a prefix: those
 * before the first that is not), *dropped those dropped over all of it.  A narrower range keeps at least
 * as many and drops at least as many. */
void isf_fractal_lod_cut(double flo, double fhi, int octaves, double lacunarity, int *kept, int *dropped);

/* ---- rAA ---- */
void isf_raa_perlin(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed);
void isf_raa_sparse(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed);
void isf_raa_worley(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int which, int seed);
void isf_raa_fractal(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int kind, int octaves,
                     double lacunarity, double gain, int seed);

/* Batch forms (isf/raa.h, "batches"): each lane the rule above gives it alone; the fractal sums' octaves over the
 * lanes side by side (docs/renderer.md, "Batches"), the others lane by lane. */
void isf_raa_perlin_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const isf_raa_lanes *w, int seed);
void isf_raa_sparse_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const isf_raa_lanes *w, int seed);
void isf_raa_worley_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const isf_raa_lanes *w, int which,
                      int seed);
void isf_raa_fractal_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const isf_raa_lanes *w, int kind,
                       int octaves, double lacunarity, double gain, int seed);
void isf_raa_fractal_lod_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const isf_raa_lanes *w,
                           const isf_raa_lanes *f, int kind, int octaves, double lacunarity, double gain, int seed);

/* The forms separately, for tests and benchmarks (each is sound on its own; the rules above choose). */
enum { ISF_NOISE_AUTO = 0, ISF_NOISE_MEAN_VALUE = 1, ISF_NOISE_LATTICE = 2, ISF_NOISE_LIPSCHITZ = 3 };
void isf_raa_perlin_form(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed, int form);
void isf_raa_sparse_form(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int seed, int form);
void isf_raa_worley_form(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int which, int seed, int form);
/* Fractal sums with every octave evaluated (no skipping): to compare against. */
void isf_raa_fractal_all(isf_raa *z, const isf_raa *x, const isf_raa *y, const isf_raa *w, int kind, int octaves,
                         double lacunarity, double gain, int seed);

/* ---- for tests and benchmarks ---- */
/* Perlin's permutation (256 entries) and the gradient of hash h: g[0..2]. */
const uint32_t *isf_perlin_permutation(void);
void isf_perlin_gradient(int h, double g[3]);
/* The gradients of the 8 corners of lattice cell (X, Y, Z); corner c = cx + 2 cy + 4 cz. */
void isf_perlin_cell_gradients(int64_t X, int64_t Y, int64_t Z, int seed, double g[8][3]);
/* The hash of lattice cell (i, j, k) for a seed; the impulses of sparse noise and the feature point
 * of worley noise in that cell, as offsets in [0, 1)^3 from the cell's lowest corner (distances are
 * computed from the offset of p in its own cell, never from absolute coordinates). */
uint64_t isf_noise_hash(int64_t i, int64_t j, int64_t k, int seed);
void isf_sparse_impulses(int64_t i, int64_t j, int64_t k, int seed, double off[][3], double weight[]);
void isf_worley_point(int64_t i, int64_t j, int64_t k, int seed, double off[3]);
/* Octave evaluations of fractal sums in rAA since the start of the process (or the last reset):
 * evaluated, and skipped (replaced by the bound of their amplitudes, or by their mean under a level of
 * detail).  Atomic; shared by all threads. */
void isf_noise_counters(uint64_t *evaluated, uint64_t *skipped);
void isf_noise_counters_reset(void);
/* Octave skipping in isf_raa_fractal, on by default; off, every octave is evaluated (to compare). */
void isf_noise_set_octave_skipping(int on);
/* The second-order forms of Perlin's and sparse noise's mean-value forms (isf_raa_perlin, isf_raa_sparse,
 * the fractal sums: the Hessian at the centre and a bound of the third derivatives; up to 1.7 times
 * narrower near a tenth of the feature size, and the fractal sums' octaves stop at radius 0.25 instead
 * of B/L), on by default; off, the plain forms (to compare).  All are sound.  Process-wide. */
void isf_noise_set_refinement(int on);

#ifdef __cplusplus
}
#endif
#endif
