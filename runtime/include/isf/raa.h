/*
 * isf/raa.h: reduced affine arithmetic (rAA) over the cells of the progressive renderer.
 *
 * A value is  x = c + u*eu + v*ev + t*et + k*ek  with eu, ev, et in [-1, 1] shared by every value of one
 * cell evaluation (the cell's image-plane u, v and depth t, Gamito & Maddock 2005, eq. 2) and ek private
 * to the value (k >= 0), together with a hull [lo, hi]: an interval that holds every value too.  The
 * affine part's range is [c - R, c + R] with R = |u| + |v| + |t| + k (eq. 3); the value's range is the
 * intersection of the two.  The affine part keeps the correlation between values (x - x is 0); the
 * hull knows what an affine form cannot say: that a sum of exponentials is positive, that the result of
 * an overflow is still above some bound.  Every rule computes both, the affine result from the affine
 * operands, the hull from the operands' ranges, and every rule that needs a domain (log, sqrt, pow,
 * recip, div) or a decision (min, max, comparisons) uses the intersected range.
 *
 * Contract of every operation (tested by tests/property):
 *   if each operand encloses a set of doubles, the result encloses the double that the point kernel
 *   computes for every combination of them, and the exact real result too, under round-to-nearest.
 * Rounding is accounted for explicitly: every coefficient's rounding error, the point kernel's own
 * rounding (1 ulp for + - * / sqrt, 2 ulps for libm calls) and the error of the approximation are added
 * to k, which is finally rounded up by a relative 2^-46 plus DBL_MIN; hull ends are rounded outward by
 * the same margins.  No rounding-mode switch is needed.
 *
 * Special values.  The affine part is either finite or "affine top" (the canonical c = NaN, u = v = t =
 * 0, k = inf): overflow, or an operand whose affine part is top.  The hull may then still be a
 * half-line: exp of a range whose upper end overflows is [e^lo, +inf], and a cell can be excluded on
 * the other side.  A half-line holds the doubles +inf (or -inf) too, never NaN.  A value that may be
 * NaN (inf - inf, 0 * inf, sin(inf)) is "top": affine top and the hull [-inf, +inf], the whole line (the
 * cell cannot be excluded; it must be refined).  A finite hull with an affine top is turned into an
 * affine form with only the private symbol (the hull, as an interval), so that later operations keep
 * affine arithmetic going.
 *
 * Values made outside these rules must give lo and hi (isf_raa_make sets them to the affine range); the
 * rAA kernels read only the affine part of their inputs xyz (isf_raa_var).
 *
 * Booleans (results of comparisons) are tri-state values in the same struct: false = {0,..,k=0},
 * true = {1,..,k=0}, undecided = {0.5,..,k=0.5}; i.e. the interval [lo, hi] within {0, 1}.
 *
 * These functions are compiled natively, once: the reference interpreter, the runtime and every JIT rAA
 * kernel call them (a kernel is a sequence of calls of these rules; compiler/codegen.cpp says why they
 * are not inlined): there is one implementation of each rule.  The batch forms below run the same
 * definitions (runtime/internal/raa_rules.h) over many cells at once.
 */
#ifndef ISF_RAA_H
#define ISF_RAA_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct isf_raa {
    double c; /* centre */
    double u; /* shared symbol e_u: image-plane horizontal */
    double v; /* shared symbol e_v: image-plane vertical */
    double t; /* shared symbol e_t: depth */
    double k; /* private symbol, k >= 0 */
    double lo, hi; /* the hull: lo <= every value <= hi (either may be infinite) */
} isf_raa;

/* ---- construction and queries ---- */
void isf_raa_const(isf_raa *z, double c);
void isf_raa_top(isf_raa *z);
/* The affine form c + u eu + v ev + t et + k ek (k >= 0), its hull the affine range. */
void isf_raa_make(isf_raa *z, double c, double u, double v, double t, double k);
/* A coordinate of the cell (a kernel's input): x's affine part; its lo and hi are not read. */
void isf_raa_var(isf_raa *z, const isf_raa *x);
/* 1 for top: the whole line, NaN included (affine top and no bound on either side). */
int isf_raa_is_top(const isf_raa *x);
/* 1 when the affine part is finite (its coefficients can be used); 0 for affine top, half-lines too. */
int isf_raa_affine_ok(const isf_raa *x);
/* An upper bound of the half-width of the range: the affine R = |u| + |v| + |t| + k (the variance <f>
 * of eq. 3b), or half the hull's width where that is smaller; inf for a half-line. */
double isf_raa_radius(const isf_raa *x);
/* lo <= every enclosed value <= hi: the affine range and the hull intersected; (-inf, inf) for top. */
void isf_raa_range(const isf_raa *x, double *lo, double *hi);
/* 1 when 0 may lie in the range (top included). */
int isf_raa_may_contain_zero(const isf_raa *x);

/* ---- arithmetic ---- */
void isf_raa_add(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_sub(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_neg(isf_raa *z, const isf_raa *x);
void isf_raa_mul(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_scale(isf_raa *z, const isf_raa *x, double c); /* x * c, c an exact constant */
void isf_raa_div(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_divc(isf_raa *z, const isf_raa *x, double c); /* x / c, c an exact constant */
void isf_raa_recip(isf_raa *z, const isf_raa *x);
void isf_raa_square(isf_raa *z, const isf_raa *x);
void isf_raa_powi(isf_raa *z, const isf_raa *x, int n); /* x^n by binary powering in the point kernel */
void isf_raa_pow(isf_raa *z, const isf_raa *x, const isf_raa *y); /* pow(x, y); 0 base for x < 0, non-integer y */
void isf_raa_sqrt(isf_raa *z, const isf_raa *x);              /* sqrt(max(x, 0)) */
void isf_raa_exp(isf_raa *z, const isf_raa *x);
void isf_raa_log(isf_raa *z, const isf_raa *x); /* log(max(x, DBL_MIN)) */
void isf_raa_sin(isf_raa *z, const isf_raa *x);
void isf_raa_cos(isf_raa *z, const isf_raa *x);
void isf_raa_abs(isf_raa *z, const isf_raa *x);
void isf_raa_min(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_max(isf_raa *z, const isf_raa *x, const isf_raa *y);
/* The same, returning which operand decides over the whole region (pruning, isf/kernel.h): ISF_CHOICE_LEFT
 * when the point kernel's min(x, y) (or max) is x's double at every point of it, ISF_CHOICE_RIGHT when it
 * is y's, else ISF_CHOICE_BOTH. */
#define ISF_CHOICE_BOTH 0
#define ISF_CHOICE_LEFT 1
#define ISF_CHOICE_RIGHT 2
int isf_raa_min_choice(isf_raa *z, const isf_raa *x, const isf_raa *y);
int isf_raa_max_choice(isf_raa *z, const isf_raa *x, const isf_raa *y);
/* In a specialised kernel: with *state decided, z = the kept operand (the other is not read); else the
 * rule, which stores a decision in *decided and returns 1 (0 when undecided, or already decided). */
int isf_raa_min_spec(isf_raa *z, const isf_raa *x, const isf_raa *y, const uint8_t *state, uint8_t *decided);
int isf_raa_max_spec(isf_raa *z, const isf_raa *x, const isf_raa *y, const uint8_t *state, uint8_t *decided);
void isf_raa_floor(isf_raa *z, const isf_raa *x);
void isf_raa_fract(isf_raa *z, const isf_raa *x); /* x - floor(x) */

/* ---- comparisons, logic and selection (tri-state booleans) ---- */
void isf_raa_lt(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_le(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_gt(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_ge(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_eq(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_ne(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_and(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_or(isf_raa *z, const isf_raa *x, const isf_raa *y);
void isf_raa_not(isf_raa *z, const isf_raa *x);
/* cond true: a; false: b; undecided: an affine join that encloses both. */
void isf_raa_select(isf_raa *z, const isf_raa *cond, const isf_raa *a, const isf_raa *b);
/* The same, returning ISF_CHOICE_LEFT when cond is true over the whole region, RIGHT when false. */
int isf_raa_select_choice(isf_raa *z, const isf_raa *cond, const isf_raa *a, const isf_raa *b);
int isf_raa_select_spec(isf_raa *z, const isf_raa *cond, const isf_raa *a, const isf_raa *b, const uint8_t *state,
                        uint8_t *decided);
/* An affine form enclosing both a and b (for any values of the shared symbols). */
void isf_raa_join(isf_raa *z, const isf_raa *a, const isf_raa *b);

/* ---- batches: lanes across cells (runtime/raa_lanes.c) ----
 * A batch holds up to ISF_LANES values in structure-of-arrays form: lane i is the value {c[i], u[i],
 * v[i], t[i], k[i], lo[i], hi[i]}.  isf_raa_X_n(n, z, ...) sets lanes 0 to n-1 of z to what isf_raa_X
 * gives for the same lanes of its operands, the same doubles, and leaves lanes ISF_LANES_WRITTEN(n) and
 * above alone (n from 0 to ISF_LANES): the vector loops run whole vectors of 4 lanes, so they may read
 * the operands' lanes up to there and write anything into z's lanes n to ISF_LANES_WRITTEN(n) - 1.  z
 * must not be one of the operands.  Constants (c of scale, divc, const; the exponent of powi; a noise's
 * seed and kind) are one for the whole batch.  The frequent rules (add, sub, neg, scale, divc, mul,
 * square, sqrt) run their common case as vector code across the lanes and the
 * full rule on the lanes it does not cover; the others run the rule lane by lane. */
#define ISF_LANES 16
#define ISF_LANES_WRITTEN(n) ((((n) + 3) & ~3) < ISF_LANES ? (((n) + 3) & ~3) : ISF_LANES)
typedef struct isf_raa_lanes {
    double c[ISF_LANES], u[ISF_LANES], v[ISF_LANES], t[ISF_LANES], k[ISF_LANES], lo[ISF_LANES], hi[ISF_LANES];
} isf_raa_lanes;
void isf_raa_lane_get(const isf_raa_lanes *b, int i, isf_raa *x);
void isf_raa_lane_set(isf_raa_lanes *b, int i, const isf_raa *x);
/* The vector code the batch forms run: ISF_LANES_BASELINE (the architecture's baseline: SSE2 on
 * x86-64) or ISF_LANES_AVX2 (chosen at start where the CPU has it).  isf_raa_lanes_use(isa) picks one
 * (tests run both) and returns the one in effect: the baseline where the CPU lacks the other. */
#define ISF_LANES_BASELINE 0
#define ISF_LANES_AVX2 1
int isf_raa_lanes_isa(void);
int isf_raa_lanes_use(int isa);

void isf_raa_const_n(int n, isf_raa_lanes *z, double c);
/* c exactly with the hull [c, c] (a folded condition in a kernel; no scalar rule: the kernels store it) */
void isf_raa_exact_n(int n, isf_raa_lanes *z, double c);
void isf_raa_var_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_add_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_sub_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_mul_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_div_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_pow_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_min_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_max_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_lt_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_le_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_gt_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_ge_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_eq_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_ne_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_and_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_or_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y);
void isf_raa_neg_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_square_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_sqrt_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_recip_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_exp_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_log_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_sin_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_cos_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_abs_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_floor_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_fract_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_not_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x);
void isf_raa_scale_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, double c);
void isf_raa_divc_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, double c);
void isf_raa_powi_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, int e);
void isf_raa_select_n(int n, isf_raa_lanes *z, const isf_raa_lanes *cond, const isf_raa_lanes *a, const isf_raa_lanes *b);
/* Specialised kernels: state and decided hold one byte a lane (the lane's choice of this node); the
 * return value counts the lanes that decided here. */
int isf_raa_min_spec_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const uint8_t *state,
                       uint8_t *decided);
int isf_raa_max_spec_n(int n, isf_raa_lanes *z, const isf_raa_lanes *x, const isf_raa_lanes *y, const uint8_t *state,
                       uint8_t *decided);
int isf_raa_select_spec_n(int n, isf_raa_lanes *z, const isf_raa_lanes *cond, const isf_raa_lanes *a,
                          const isf_raa_lanes *b, const uint8_t *state, uint8_t *decided);

#ifdef __cplusplus
}
#endif
#endif
