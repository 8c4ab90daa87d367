/*
 * The batch forms of the rAA rules (isf/raa.h, "batches"): each rule over up to ISF_LANES values at once,
 * in structure-of-arrays form, for the batched kernels.
 *
 * A rule with a lane form (raa_rules.h: its common case without a branch) runs it over every lane in a
 * loop the compiler vectorises, noting the lanes where the common case does not hold, then the full
 * rule (raa.c) on those lanes alone.  The full rule begins with the same lane form, so a lane gets the
 * doubles it would get alone: both are one definition compiled twice, and IEEE operations round the
 * same in a vector register as in a scalar one (no contraction: -ffp-contract=off).  The other rules
 * run lane by lane.
 *
 * Each vectorised loop is compiled twice, for the architecture's baseline and (on x86-64) for AVX2,
 * and the code to run is chosen once at start from the CPU (isf_raa_lanes_use picks one, for tests).
 */
#include "noise_rules.h"

#include "isf/noise.h"

#include <stdatomic.h>

static inline isf_raa get(const isf_raa_lanes *b, int i) {
    isf_raa x = {b->c[i], b->u[i], b->v[i], b->t[i], b->k[i], b->lo[i], b->hi[i]};
    return x;
}
static inline void put(isf_raa_lanes *b, int i, const isf_raa *x) {
    b->c[i] = x->c;
    b->u[i] = x->u;
    b->v[i] = x->v;
    b->t[i] = x->t;
    b->k[i] = x->k;
    b->lo[i] = x->lo;
    b->hi[i] = x->hi;
}
static inline int neutral_lane(const isf_raa_lanes *b, int i) { return b->lo[i] == -INFINITY && b->hi[i] == INFINITY; }
void isf_raa_lane_get(const isf_raa_lanes *b, int i, isf_raa *x) { *x = get(b, i); }
void isf_raa_lane_set(isf_raa_lanes *b, int i, const isf_raa *x) { put(b, i, x); }

/* ---- the code in use ---- */

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define HAVE_AVX2_CODE 1
#define AVX2 __attribute__((target("avx2")))
static int cpu_isa(void) { return __builtin_cpu_supports("avx2") ? ISF_LANES_AVX2 : ISF_LANES_BASELINE; }
#else
#define HAVE_AVX2_CODE 0
static int cpu_isa(void) { return ISF_LANES_BASELINE; }
#endif

static _Atomic int g_isa = -1;
static inline int isa(void) {
    int i = atomic_load_explicit(&g_isa, memory_order_relaxed);
    if (i < 0) {
        i = cpu_isa();
        atomic_store_explicit(&g_isa, i, memory_order_relaxed);
    }
    return i;
}
int isf_raa_lanes_isa(void) { return isa(); }
int isf_raa_lanes_use(int want) {
    int i = want == ISF_LANES_AVX2 && cpu_isa() == ISF_LANES_AVX2 ? ISF_LANES_AVX2 : ISF_LANES_BASELINE;
    atomic_store_explicit(&g_isa, i, memory_order_relaxed);
    return i;
}

#define ALWAYS static inline __attribute__((always_inline))
#define LANES(p) isf_raa_lanes *restrict p
#define CLANES(p) const isf_raa_lanes *restrict p

/* The entry point of a vectorised rule: its loop (NAME##_loop) compiled for each instruction set. */
#if HAVE_AVX2_CODE
#define DISPATCH(ret, name, params, args)                                                                          \
    AVX2 static ret name##_avx2 params { return name##_loop args; }                                               \
    static ret name##_base params { return name##_loop args; }                                                    \
    ret isf_raa_##name##_n params { return isa() == ISF_LANES_AVX2 ? name##_avx2 args : name##_base args; }
#else
#define DISPATCH(ret, name, params, args)                                                                          \
    ret isf_raa_##name##_n params { return name##_loop args; }
#endif

/* ---- rules with a lane form ---- */

/* The lanes a vectorised loop runs: n rounded up to a multiple of 4 (at most ISF_LANES), so that no lane
 * is left to the loop's scalar remainder, which costs about twice a whole vector (bench/raa_lanes: the
 * sphere's chain of rules over 3 lanes took 2.1 times as long as over 4).  The lanes from n on hold
 * whatever the batch holds there (a batch has ISF_LANES lanes); what they compute is written to their
 * lanes of z, which isf/raa.h leaves to the batch forms (ISF_LANES_WRITTEN), and the rule is never run
 * on them. */
ALWAYS int vector_lanes(int n) { return ISF_LANES_WRITTEN(n); }

/* The shape of every vectorised loop: LOAD reads lane i's operands, LANE is the lane form (it sets r and
 * says whether it holds), RULE the full rule, run afterwards on the lanes where LANE did not hold. */
#define LANES_THEN_RULE(n, z, LOAD, LANE, RULE)                                                                    \
    do {                                                                                                           \
        unsigned char left_[ISF_LANES];                                                                            \
        int any_ = 0, nv_ = vector_lanes(n);                                                                       \
        for (int i = 0; i < nv_; i++) {                                                                            \
            LOAD;                                                                                                  \
            isf_raa r;                                                                                             \
            int ok_ = (LANE);                                                                                      \
            put(z, i, &r);                                                                                         \
            left_[i] = (unsigned char)(!ok_ & (i < (n)));                                                          \
            any_ |= left_[i];                                                                                      \
        }                                                                                                          \
        if (any_)                                                                                                  \
            for (int i = 0; i < (n); i++)                                                                          \
                if (left_[i]) {                                                                                    \
                    LOAD;                                                                                          \
                    isf_raa r;                                                                                     \
                    RULE;                                                                                          \
                    put(z, i, &r);                                                                                 \
                }                                                                                                  \
    } while (0)

#define UNARY_LANES(name)                                                                                         \
    ALWAYS void name##_loop(int n, LANES(z), CLANES(x)) {                                                          \
        LANES_THEN_RULE(n, z, isf_raa a = get(x, i), name##_lane(&r, &a), isf_raa_##name(&r, &a));                 \
    }                                                                                                              \
    DISPATCH(void, name, (int n, LANES(z), CLANES(x)), (n, z, x))

/* the vector loop LOOP of a binary rule: its lane form LANE, then the full RULE on the lanes left */
#define BINARY_LOOP(loop, lane, rule)                                                                             \
    ALWAYS void loop(int n, LANES(z), CLANES(x), CLANES(y)) {                                                      \
        LANES_THEN_RULE(n, z, isf_raa a = get(x, i); isf_raa b = get(y, i), lane(&r, &a, &b), rule(&r, &a, &b));  \
    }
#define BINARY_LANES(name)                                                                                        \
    BINARY_LOOP(name##_loop, name##_lane, isf_raa_##name)                                                          \
    DISPATCH(void, name, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))

/* add and sub: a batch whose lanes are all plain (neutral, finite) takes the affine sums alone, as the
 * rule does for such a pair; else the lane form, the interval image included. */
#define SUM_LANES(name)                                                                                           \
    ALWAYS void name##_loop(int n, LANES(z), CLANES(x), CLANES(y)) {                                               \
        int plain = 1;                                                                                             \
        for (int i = 0; i < n; i++) {                                                                              \
            isf_raa a = get(x, i), b = get(y, i);                                                                  \
            plain &= plain_pair(&a, &b);                                                                           \
        }                                                                                                          \
        if (plain) { /* (over the vector's lanes, as LANES_THEN_RULE) */                                          \
            for (int i = 0; i < vector_lanes(n); i++) {                                                            \
                isf_raa a = get(x, i), b = get(y, i), r;                                                           \
                name##_affine(&r, &a, &b);                                                                         \
                put(z, i, &r);                                                                                     \
            }                                                                                                      \
            return;                                                                                                \
        }                                                                                                          \
        name##_lanes_loop(n, z, x, y);                                                                             \
    }
BINARY_LOOP(add_lanes_loop, add_lane, isf_raa_add)
BINARY_LOOP(sub_lanes_loop, sub_lane, isf_raa_sub)
SUM_LANES(add)
SUM_LANES(sub)
DISPATCH(void, add, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))
DISPATCH(void, sub, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))
/* mul: a batch whose every y (or every x) is exact, as a param is in every lane, takes the scale rule's
 * lane form with that lane's constant, as the rule does for such a pair (isf_raa_mul: y exact first);
 * else the lane form, which leaves exact operands to the rule. */
BINARY_LOOP(mul_lanes_loop, mul_lane, isf_raa_mul)
ALWAYS void mul_by_exact_loop(int n, LANES(z), CLANES(x), CLANES(e), int e_is_x) {
    LANES_THEN_RULE(n, z, isf_raa a = get(x, i); isf_raa c = get(e, i),
                    scale_lane(&r, &a, c.c) & (e_is_x ? !exact_value(&a) : 1),
                    e_is_x ? isf_raa_mul(&r, &c, &a) : isf_raa_mul(&r, &a, &c));
}
ALWAYS void mul_loop(int n, LANES(z), CLANES(x), CLANES(y)) {
    int ex = 1, ey = 1;
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i);
        ex &= exact_value(&a);
        ey &= exact_value(&b);
    }
    if (ey) {
        mul_by_exact_loop(n, z, x, y, 0); /* x * y.c */
        return;
    }
    if (ex) {
        mul_by_exact_loop(n, z, y, x, 1); /* y * x.c, where y is not exact too */
        return;
    }
    mul_lanes_loop(n, z, x, y);
}
DISPATCH(void, mul, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))
UNARY_LANES(neg)
UNARY_LANES(abs)
UNARY_LANES(square)
UNARY_LANES(sqrt)
UNARY_LANES(var)

ALWAYS void scale_loop(int n, LANES(z), CLANES(x), double c) {
    LANES_THEN_RULE(n, z, isf_raa a = get(x, i), scale_lane(&r, &a, c), isf_raa_scale(&r, &a, c));
}
DISPATCH(void, scale, (int n, LANES(z), CLANES(x), double c), (n, z, x, c))
ALWAYS void divc_loop(int n, LANES(z), CLANES(x), double c) {
    LANES_THEN_RULE(n, z, isf_raa a = get(x, i), divc_lane(&r, &a, c), isf_raa_divc(&r, &a, c));
}
DISPATCH(void, divc, (int n, LANES(z), CLANES(x), double c), (n, z, x, c))

/* ---- the others, lane by lane ---- */

#define UNARY_EACH(name)                                                                                          \
    void isf_raa_##name##_n(int n, LANES(z), CLANES(x)) {                                                          \
        for (int i = 0; i < n; i++) {                                                                              \
            isf_raa a = get(x, i), r;                                                                              \
            isf_raa_##name(&r, &a);                                                                                \
            put(z, i, &r);                                                                                         \
        }                                                                                                          \
    }
#define BINARY_EACH(name)                                                                                         \
    void isf_raa_##name##_n(int n, LANES(z), CLANES(x), CLANES(y)) {                                               \
        for (int i = 0; i < n; i++) {                                                                              \
            isf_raa a = get(x, i), b = get(y, i), r;                                                               \
            isf_raa_##name(&r, &a, &b);                                                                            \
            put(z, i, &r);                                                                                         \
        }                                                                                                          \
    }

BINARY_EACH(div)
BINARY_EACH(pow)
BINARY_EACH(lt)
BINARY_EACH(le)
BINARY_EACH(gt)
BINARY_EACH(ge)
BINARY_EACH(eq)
BINARY_EACH(ne)
BINARY_EACH(and)
BINARY_EACH(or)
UNARY_EACH(recip)
UNARY_EACH(exp)
UNARY_EACH(log)
UNARY_EACH(sin)
UNARY_EACH(cos)
UNARY_EACH(floor)
UNARY_EACH(fract)
UNARY_EACH(not)

void isf_raa_const_n(int n, LANES(z), double c) {
    isf_raa r;
    isf_raa_const(&r, c);
    for (int i = 0; i < n; i++) put(z, i, &r);
}
void isf_raa_exact_n(int n, LANES(z), double c) {
    isf_raa r = {c, 0.0, 0.0, 0.0, 0.0, c, c};
    for (int i = 0; i < n; i++) put(z, i, &r);
}
void isf_raa_powi_n(int n, LANES(z), CLANES(x), int e) {
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), r;
        isf_raa_powi(&r, &a, e);
        put(z, i, &r);
    }
}
void isf_raa_select_n(int n, LANES(z), CLANES(cond), CLANES(a), CLANES(b)) {
    for (int i = 0; i < n; i++) {
        isf_raa c = get(cond, i), p = get(a, i), q = get(b, i), r;
        isf_raa_select(&r, &c, &p, &q);
        put(z, i, &r);
    }
}
/* min and max: the lane form of minmax, with its choice; the specialised forms keep a decided lane's
 * operand and write decided[i] only where the lane decides (isf_raa_min_spec). */
ALWAYS void minmax_loop(int n, LANES(z), CLANES(x), CLANES(y), int is_max) {
    LANES_THEN_RULE(n, z, isf_raa a = get(x, i); isf_raa b = get(y, i); int c = 0; (void)c,
                    minmax_lane(&r, &a, &b, is_max, &c),
                    is_max ? isf_raa_max(&r, &a, &b) : isf_raa_min(&r, &a, &b));
}
ALWAYS int minmax_spec_loop(int n, LANES(z), CLANES(x), CLANES(y), const uint8_t *restrict state,
                            uint8_t *restrict decided, int is_max) {
    unsigned char left[ISF_LANES];
    int any = 0, count = 0, all_kept = 1;
    for (int i = 0; i < n; i++) all_kept &= state[i] != ISF_CHOICE_BOTH;
    if (all_kept) { /* (a batch under one specialisation that decided this choice: its operand, a copy) */
        for (int i = 0; i < n; i++) {
            isf_raa a = get(x, i), b = get(y, i), r;
            select_raa(&r, state[i] == ISF_CHOICE_LEFT, &a, &b);
            put(z, i, &r);
        }
        return 0;
    }
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), r, m;
        int c, ok = minmax_lane(&m, &a, &b, is_max, &c);
        int st = state[i], kept = st != ISF_CHOICE_BOTH;
        isf_raa kv;
        select_raa(&kv, st == ISF_CHOICE_LEFT, &a, &b);
        select_raa(&r, kept, &kv, &m);
        put(z, i, &r);
        int dec = (!kept) & ok & (c != ISF_CHOICE_BOTH);
        uint8_t old = decided[i];
        decided[i] = (uint8_t)(dec ? c : old);
        count += dec;
        left[i] = (unsigned char)((!kept) & (!ok));
        any |= (!kept) & (!ok);
    }
    if (any)
        for (int i = 0; i < n; i++)
            if (left[i]) {
                isf_raa a = get(x, i), b = get(y, i), r;
                count += is_max ? isf_raa_max_spec(&r, &a, &b, &state[i], &decided[i])
                                : isf_raa_min_spec(&r, &a, &b, &state[i], &decided[i]);
                put(z, i, &r);
            }
    return count;
}
ALWAYS void min_loop(int n, LANES(z), CLANES(x), CLANES(y)) { minmax_loop(n, z, x, y, 0); }
ALWAYS void max_loop(int n, LANES(z), CLANES(x), CLANES(y)) { minmax_loop(n, z, x, y, 1); }
ALWAYS int min_spec_loop(int n, LANES(z), CLANES(x), CLANES(y), const uint8_t *restrict state, uint8_t *restrict decided) {
    return minmax_spec_loop(n, z, x, y, state, decided, 0);
}
ALWAYS int max_spec_loop(int n, LANES(z), CLANES(x), CLANES(y), const uint8_t *restrict state, uint8_t *restrict decided) {
    return minmax_spec_loop(n, z, x, y, state, decided, 1);
}
DISPATCH(void, min, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))
DISPATCH(void, max, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))
DISPATCH(int, min_spec, (int n, LANES(z), CLANES(x), CLANES(y), const uint8_t *restrict state, uint8_t *restrict decided),
         (n, z, x, y, state, decided))
DISPATCH(int, max_spec, (int n, LANES(z), CLANES(x), CLANES(y), const uint8_t *restrict state, uint8_t *restrict decided),
         (n, z, x, y, state, decided))
int isf_raa_select_spec_n(int n, LANES(z), CLANES(cond), CLANES(a), CLANES(b), const uint8_t *state,
                          uint8_t *decided) {
    int count = 0;
    for (int i = 0; i < n; i++) {
        isf_raa c = get(cond, i), p = get(a, i), q = get(b, i), r;
        count += isf_raa_select_spec(&r, &c, &p, &q, &state[i], &decided[i]);
        put(z, i, &r);
    }
    return count;
}

/* ---- the noises (runtime/noise.c): Perlin's as vector loops, the others lane by lane ---- */

/* Perlin's point function at n <= ISF_LANES points (cx[i], cy[i], cz[i]), as isf_perlin gives it: value v,
 * gradient g and, when so, the Hessian hs.  Lane i takes the seed seeds[per_lane ? i : 0] (per_lane and so
 * are constants where it is inlined).  The cells' coordinates are taken in 32 bits; a lane among `want`
 * (every lane where want is NULL) whose point lies 2^31 cells out or more takes isf_perlin itself, or
 * isf_perlin_hessian.  One core for the rules' centres (one seed) and the fractal sums' point function
 * (its octaves side by side, each with its seed). */
ALWAYS void perlin_lanes(int n, const double *cx, const double *cy, const double *cz, const int *seeds, int per_lane,
                         int so, const unsigned char *want, double *v, double g[3][ISF_LANES], double hs[6][ISF_LANES]) {
    /* (g NULL, a constant where it is inlined: the values alone, with the same doubles) */
    unsigned char far[ISF_LANES];
    int any_far = 0;
    for (int i = 0; i < n; i++) {
        double p[3] = {cx[i], cy[i], cz[i]}, fl[3], t[3], gi[3], hi[6];
        perlin_cell_of(p, fl, t);
        int near = (fabs(fl[0]) < 0x1p31) & (fabs(fl[1]) < 0x1p31) & (fabs(fl[2]) < 0x1p31);
        uint32_t h[8];
        perlin_hashes((uint32_t)(int32_t)(near ? fl[0] : 0.0), (uint32_t)(int32_t)(near ? fl[1] : 0.0),
                      (uint32_t)(int32_t)(near ? fl[2] : 0.0), perlin_seed(seeds[per_lane ? i : 0]), h);
        v[i] = perlin_point_hess(t, h, g ? gi : NULL, so ? hi : NULL);
        if (g) g[0][i] = gi[0], g[1][i] = gi[1], g[2][i] = gi[2];
        if (so)
            for (int k = 0; k < 6; k++) hs[k][i] = hi[k];
        far[i] = (unsigned char)((!near) & (want ? want[i] : 1));
        any_far |= far[i];
    }
    if (any_far)
        for (int i = 0; i < n; i++)
            if (far[i]) {
                double p[3] = {cx[i], cy[i], cz[i]}, gi[3], hi[6];
                int seed = seeds[per_lane ? i : 0];
                v[i] = so ? isf_perlin_hessian(p, seed, gi, hi) : isf_perlin(p, seed, g ? gi : NULL);
                if (g) g[0][i] = gi[0], g[1][i] = gi[1], g[2][i] = gi[2];
                if (so)
                    for (int k = 0; k < 6; k++) hs[k][i] = hi[k];
            }
}
ALWAYS void perlin_centres(int n, const double *cx, const double *cy, const double *cz, int seed, int so,
                           const unsigned char *want, double *v, double g[3][ISF_LANES], double hs[6][ISF_LANES]) {
    perlin_lanes(n, cx, cy, cz, &seed, 0, so, want, v, g, hs);
}
ALWAYS void perlin_points_loop(int n, const double q[3][ISF_LANES], const int *seeds, double *v, double g[3][ISF_LANES]) {
    perlin_lanes(n, q[0], q[1], q[2], seeds, 1, 0, NULL, v, g, NULL);
}
ALWAYS void perlin_values_loop(int n, const double q[3][ISF_LANES], const int *seeds, double *v) {
    perlin_lanes(n, q[0], q[1], q[2], seeds, 1, 0, NULL, v, NULL, NULL);
}
#if HAVE_AVX2_CODE
AVX2 static void perlin_points_avx2(int n, const double q[3][ISF_LANES], const int *seeds, double *v, double g[3][ISF_LANES]) {
    perlin_points_loop(n, q, seeds, v, g);
}
AVX2 static void perlin_values_avx2(int n, const double q[3][ISF_LANES], const int *seeds, double *v) {
    perlin_values_loop(n, q, seeds, v);
}
#endif
static void perlin_points_base(int n, const double q[3][ISF_LANES], const int *seeds, double *v, double g[3][ISF_LANES]) {
    perlin_points_loop(n, q, seeds, v, g);
}
static void perlin_values_base(int n, const double q[3][ISF_LANES], const int *seeds, double *v) {
    perlin_values_loop(n, q, seeds, v);
}
void isf__perlin_points(int n, const double q[3][ISF_LANES], const int *seeds, double *v, double g[3][ISF_LANES]) {
#if HAVE_AVX2_CODE
    if (isa() == ISF_LANES_AVX2) {
        if (g) perlin_points_avx2(n, q, seeds, v, g);
        else perlin_values_avx2(n, q, seeds, v);
        return;
    }
#endif
    if (g) perlin_points_base(n, q, seeds, v, g);
    else perlin_values_base(n, q, seeds, v);
}

/* Whether some lane's region (radius rq) is in the second-order form's range: then the batch computes the
 * Hessians at its centres. */
ALWAYS int some_second_order(int n, const double *rq) {
    int some = 0;
    for (int i = 0; i < n; i++) some |= second_order_helps(rq[i]);
    return some;
}

/* Perlin's mean-value form of lane i over its region qs, from perlin_centres' values (so: with Hessians). */
ALWAYS void lane_mean_value(isf_raa *z, const isf_raa qs[3], int i, const double *rq, const double *v,
                            const double g[3][ISF_LANES], const double hs[6][ISF_LANES], int so) {
    double gi[3] = {g[0][i], g[1][i], g[2][i]}, hi[6];
    for (int k = 0; k < 6; k++) hi[k] = so ? hs[k][i] : 0.0;
    perlin_mean_value(z, qs, rq[i], v[i], gi, so ? hi : NULL);
}

/* Perlin's noise over a batch: its mean-value form (noise.c's perlin_raa, which the rule always takes)
 * with the point function at the centres as one vector loop, the Hessians too where a lane's region is
 * in the second-order form's range; a lane whose coordinates are not all affine gets the global bound,
 * as in the rule, and one whose centre lies 2^31 cells out or more the point function of the rule. */
ALWAYS void perlin_loop(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int seed) {
    double rq[ISF_LANES], v[ISF_LANES], g[3][ISF_LANES], hs[6][ISF_LANES];
    unsigned char ok[ISF_LANES];
    for (int i = 0; i < n; i++) {
        isf_raa qs[3] = {get(x, i), get(y, i), get(w, i)};
        ok[i] = (unsigned char)(affine_ok(&qs[0]) & affine_ok(&qs[1]) & affine_ok(&qs[2]));
        rq[i] = region_radius(qs);
    }
    int so = isf__second_order() && some_second_order(n, rq);
    perlin_centres(n, x->c, y->c, w->c, seed, so, ok, v, g, hs);
    for (int i = 0; i < n; i++) {
        isf_raa qs[3] = {get(x, i), get(y, i), get(w, i)}, nn, gl, r;
        lane_mean_value(&nn, qs, i, rq, v, g, hs, so);
        perlin_global(&gl);
        select_raa(&r, ok[i], &nn, &gl);
        put(z, i, &r);
    }
}
DISPATCH(void, perlin, (int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int seed), (n, z, x, y, w, seed))
void isf_raa_sparse_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int seed) {
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), r;
        isf_raa_sparse(&r, &a, &b, &c, seed);
        put(z, i, &r);
    }
}
void isf_raa_worley_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int which, int seed) {
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), r;
        isf_raa_worley(&r, &a, &b, &c, which, seed);
        put(z, i, &r);
    }
}
/* A fractal sum over a batch: noise.c's octave loop (fractal) with the lanes side by side, every step of an
 * octave in a vector loop (the scale of the coordinates, the region's radius, Perlin's point function at
 * the centres, its mean-value form, the kind's term, the weighted sum).  A lane stops at its own octave
 * (octave skipping: its region's radius; stop[i] is that octave, octaves while it has not stopped); a
 * lane where a lane form does not hold is computed by the rule alone (isf_raa_fractal), so every lane
 * gets the rule's doubles. */
ALWAYS void fractal_kind_loop(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), CLANES(f), int kind, int plain,
                              int octaves, double lacunarity, double gain, int seed, int skip) {
    unsigned char ok[ISF_LANES];
    int stop[ISF_LANES];
    double rin[ISF_LANES], flo[ISF_LANES], fhi[ISF_LANES];
    isf_raa_lanes sum, q[3];
    double rq[ISF_LANES], v[ISF_LANES], g[3][ISF_LANES], hs[6][ISF_LANES];
    int want_so = isf__second_order(); /* (the second-order form: the Hessians at the centres) */
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), s;
        isf_raa in[3] = {a, b, c};
        ok[i] = (unsigned char)(affine_ok(&a) & affine_ok(&b) & affine_ok(&c));
        rin[i] = region_radius(in);
        stop[i] = octaves;
        if (f) { /* a level of detail: the lane's octaves end at the first its footprints may drop */
            isf_raa fi = get(f, i);
            isf_raa_range(&fi, &flo[i], &fhi[i]);
            stop[i] = isf__lod_prefix(flo[i], fhi[i], octaves, lacunarity);
        }
        set_exact(&s, 0.0); /* (isf_raa_const of 0) */
        put(&sum, i, &s);
    }
    double amp = 1, freq = 1;
    for (int o = 0; o < octaves; o++) {
        int any = 0;
        for (int i = 0; i < n; i++) {
            int was = stop[i] > o, act = was & !octave_stops(skip, rin[i], freq, want_so);
            stop[i] = (was & !act) ? o : stop[i]; /* (after this, the lane computes octave o iff stop[i] > o) */
            any |= act;
            isf_raa a = get(x, i), b = get(y, i), c = get(w, i), qa, qb, qc;
            int fine;
            if (plain) { /* (every coordinate neutral: the scale rule's plain case, what its lane form gives) */
                scale_plain(&qa, &a, freq);
                scale_plain(&qb, &b, freq);
                scale_plain(&qc, &c, freq);
                fine = fabs(freq) < INFINITY;
            } else {
                fine = scale_lane(&qa, &a, freq) & scale_lane(&qb, &b, freq) & scale_lane(&qc, &c, freq);
            }
            fine &= affine_ok(&qa) & affine_ok(&qb) & affine_ok(&qc);
            ok[i] &= (unsigned char)(!act | fine);
            isf_raa qs[3] = {qa, qb, qc};
            rq[i] = region_radius(qs);
            put(&q[0], i, &qa);
            put(&q[1], i, &qb);
            put(&q[2], i, &qc);
        }
        if (!any) break;
        /* Perlin's point function at the centres, the Hessians where a lane's region is in the second-order
         * form's range (every lane's else) */
        int so = want_so && some_second_order(n, rq);
        unsigned char live[ISF_LANES];
        for (int i = 0; i < n; i++) live[i] = (unsigned char)((stop[i] > o) & ok[i]);
        perlin_centres(n, q[0].c, q[1].c, q[2].c, seed + o, so, live, v, g, hs);
        for (int i = 0; i < n; i++) {
            isf_raa qs[3] = {get(&q[0], i), get(&q[1], i), get(&q[2], i)}, nn, wt, acc, s = get(&sum, i), r;
            lane_mean_value(&nn, qs, i, rq, v, g, hs, so);
            /* the term: n, |n| (turbulence) or (1 - |n|)^2 (ridged) */
            isf_raa an, one, d, term = nn;
            int fine = 1;
            if (kind != ISF_FRACTAL_FBM) { /* (a constant in each kind's loop) */
                fine &= abs_lane(&an, &nn);
                term = an;
            }
            if (kind == ISF_FRACTAL_RIDGED) {
                set_exact(&one, 1.0); /* (isf_raa_const of 1) */
                fine &= sub_lane(&d, &one, &an);
                fine &= square_lane(&term, &d);
            }
            if (plain) { /* (fbm of neutral coordinates: the mean-value form, the terms and the sum are neutral) */
                scale_plain(&wt, &term, amp);
                add_affine(&acc, &s, &wt);
                fine &= (fabs(amp) < INFINITY) & (!top_in(&term)) & (!top_in(&s)) & (!top_in(&wt));
            } else {
                fine &= scale_lane(&wt, &term, amp);
                fine &= add_lane(&acc, &s, &wt);
            }
            int on = stop[i] > o;
            ok[i] &= (unsigned char)(!on | fine);
            select_raa(&r, on, &acc, &s);
            put(&sum, i, &r);
        }
        amp *= gain;
        freq *= lacunarity;
    }
    uint64_t done = 0, skipped = 0;
    for (int i = 0; i < n; i++) {
        isf_raa r;
        if (!ok[i]) {
            isf_raa a = get(x, i), b = get(y, i), c = get(w, i);
            if (f) {
                isf_raa fi = get(f, i);
                isf_raa_fractal_lod(&r, &a, &b, &c, &fi, kind, octaves, lacunarity, gain, seed); /* (counts itself) */
            } else {
                isf_raa_fractal(&r, &a, &b, &c, kind, octaves, lacunarity, gain, seed);
            }
        } else {
            r = get(&sum, i);
            if (stop[i] < octaves) {
                double amp_i = 1, freq_i = 1;
                for (int o = 0; o < stop[i]; o++) amp_i *= gain, freq_i *= lacunarity;
                if (f) isf__fractal_tail_lod(&r, kind, stop[i], octaves, amp_i, freq_i, lacunarity, gain, flo[i], fhi[i]);
                else isf__fractal_tail(&r, kind, stop[i], octaves, amp_i, gain);
                skipped += (uint64_t)(octaves - stop[i]);
            }
            done += (uint64_t)stop[i];
        }
        put(z, i, &r);
    }
    isf__count_octaves(done, skipped);
}
/* (each kind its own loop: the term of the others is not computed) */
/* (f: the footprints of a level of detail, or NULL) */
ALWAYS void fractal_lanes_loop(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), CLANES(f), int kind, int octaves,
                               double lacunarity, double gain, int seed, int skip) {
    int plain = 1;
    for (int i = 0; i < n; i++) plain &= neutral_lane(x, i) & neutral_lane(y, i) & neutral_lane(w, i);
    /* (each kind its own loop, with and without footprints) */
#define KIND_LOOP(F)                                                                                          \
    do {                                                                                                      \
        if (kind == ISF_FRACTAL_TURBULENCE)                                                                   \
            fractal_kind_loop(n, z, x, y, w, F, ISF_FRACTAL_TURBULENCE, 0, octaves, lacunarity, gain, seed, skip); \
        else if (kind == ISF_FRACTAL_RIDGED)                                                                  \
            fractal_kind_loop(n, z, x, y, w, F, ISF_FRACTAL_RIDGED, 0, octaves, lacunarity, gain, seed, skip);     \
        else if (plain)                                                                                       \
            fractal_kind_loop(n, z, x, y, w, F, ISF_FRACTAL_FBM, 1, octaves, lacunarity, gain, seed, skip);        \
        else                                                                                                  \
            fractal_kind_loop(n, z, x, y, w, F, ISF_FRACTAL_FBM, 0, octaves, lacunarity, gain, seed, skip);        \
    } while (0)
    if (f) KIND_LOOP(f);
    else KIND_LOOP(NULL);
#undef KIND_LOOP
}
static void isf_raa_fractal_lanes_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), CLANES(f), int kind, int octaves,
                                    double lacunarity, double gain, int seed, int skip);
DISPATCH(void, fractal_lanes,
         (int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), CLANES(f), int kind, int octaves, double lacunarity,
          double gain, int seed, int skip),
         (n, z, x, y, w, f, kind, octaves, lacunarity, gain, seed, skip))

void isf_raa_fractal_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int kind, int octaves, double lacunarity,
                       double gain, int seed) {
    int known = kind == ISF_FRACTAL_FBM || kind == ISF_FRACTAL_TURBULENCE || kind == ISF_FRACTAL_RIDGED;
    if (known && octaves >= 1) {
        isf_raa_fractal_lanes_n(n, z, x, y, w, NULL, kind, octaves, lacunarity, gain, seed, isf__octave_skipping());
        return;
    }
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), r;
        isf_raa_fractal(&r, &a, &b, &c, kind, octaves, lacunarity, gain, seed);
        put(z, i, &r);
    }
}
/* Under a level of detail: each lane's octaves end at the first its footprints (lane i of f) may drop,
 * the tail as isf_raa_fractal_lod has it. */
void isf_raa_fractal_lod_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), CLANES(f), int kind, int octaves,
                           double lacunarity, double gain, int seed) {
    int known = kind == ISF_FRACTAL_FBM || kind == ISF_FRACTAL_TURBULENCE || kind == ISF_FRACTAL_RIDGED;
    if (known && octaves >= 1) {
        /* every lane's footprints keep every octave (no level of detail, among others: F about 0): the
         * sums without a cut (the same doubles as the rule, which finds the same from the hull) */
        double top = isf__lod_top_frequency(octaves, lacunarity);
        int all = 1;
        for (int i = 0; i < n; i++) all &= isf__lod_keeps_all(top, f->lo[i], f->hi[i]);
        isf_raa_fractal_lanes_n(n, z, x, y, w, all ? NULL : f, kind, octaves, lacunarity, gain, seed,
                                isf__octave_skipping());
        return;
    }
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), fi = get(f, i), r;
        isf_raa_fractal_lod(&r, &a, &b, &c, &fi, kind, octaves, lacunarity, gain, seed);
        put(z, i, &r);
    }
}
/* The level of detail's depth input, lane by lane (a few rules; 0 in every lane without a level of detail). */
void isf_raa_lod_depth_n(int n, LANES(z), const isf_raa_lanes xyz[3], const double g[4], double s) {
    for (int i = 0; i < n; i++) {
        isf_raa c[3] = {get(&xyz[0], i), get(&xyz[1], i), get(&xyz[2], i)}, r;
        isf_raa_lod_depth(&r, c, g, s);
        put(z, i, &r);
    }
}
