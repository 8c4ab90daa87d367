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
#include "cell_coords.h"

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

/* ---- the cells' coordinates (isf_cell_coords, cell_coords.h) ---- */

/* box[0..5][j]: lane j's ua, ub, va, vb, ta, tb */
ALWAYS void cell_coords_loop(int n, const isf_camera *cam, const double (*restrict box)[ISF_LANES], isf_raa_lanes xyz[3]) {
    for (int i = 0; i < 3; i++) {
        isf_raa_lanes *restrict x = &xyz[i];
        for (int j = 0; j < n; j++) {
            isf_raa r;
            cell_coord(cam, i, box[0][j], box[1][j], box[2][j], box[3][j], box[4][j], box[5][j], &r);
            put(x, j, &r);
        }
    }
}
DISPATCH(void, cell_coords, (int n, const isf_camera *cam, const double (*box)[ISF_LANES], isf_raa_lanes xyz[3]), (n, cam, box, xyz))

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
 * are constants where it is inlined), whose lattice offsets are hashed[per_lane ? i : 0] (perlin_seed of
 * it) where hashed is not NULL.  The cells' coordinates are taken in 32 bits; a lane among `want`
 * (every lane where want is NULL) whose point lies 2^31 cells out or more takes isf_perlin itself, or
 * isf_perlin_hessian.  One core for the rules' centres (one seed) and the fractal sums' point function
 * (its octaves side by side, each with its seed). */
/* Lane i's cell: p's offset t in it and its corners' gradients h (perlin_cell_of, perlin_hashes), the cell
 * taken at 0 unless it lies within 2^31 cells of the origin (the return value). */
/* (perlin_hash_cell: the hashing alone, for the cell whose lowest corner is fl, as lane i's seed has it) */
ALWAYS int perlin_hash_cell(int i, const double fl[3], const int *seeds, const uint32_t *hashed, int per_lane,
                            uint32_t h[8]) {
    int near = (fabs(fl[0]) < 0x1p31) & (fabs(fl[1]) < 0x1p31) & (fabs(fl[2]) < 0x1p31);
    perlin_hashes((uint32_t)(int32_t)(near ? fl[0] : 0.0), (uint32_t)(int32_t)(near ? fl[1] : 0.0),
                  (uint32_t)(int32_t)(near ? fl[2] : 0.0), hashed ? hashed[per_lane ? i : 0] : perlin_seed(seeds[per_lane ? i : 0]), h);
    return near;
}
ALWAYS int perlin_lane_cell(int i, const double *cx, const double *cy, const double *cz, const int *seeds,
                            const uint32_t *hashed, int per_lane, double t[3], uint32_t h[8]) {
    double p[3] = {cx[i], cy[i], cz[i]}, fl[3];
    perlin_cell_of(p, fl, t);
    /* (perlin_hash_cell's lines, written out: calling it here, the same doubles, cost the value loops
     * 0.9 % more instructions, clang vectorising them otherwise; orbit at 320 x 240) */
    int near = (fabs(fl[0]) < 0x1p31) & (fabs(fl[1]) < 0x1p31) & (fabs(fl[2]) < 0x1p31);
    perlin_hashes((uint32_t)(int32_t)(near ? fl[0] : 0.0), (uint32_t)(int32_t)(near ? fl[1] : 0.0),
                  (uint32_t)(int32_t)(near ? fl[2] : 0.0), hashed ? hashed[per_lane ? i : 0] : perlin_seed(seeds[per_lane ? i : 0]), h);
    return near;
}
/* Lanes i0 to i1 - 1 of a four of perlin_lanes, each lane's cell hashed (shared: NULL) or all of them in the cell
 * whose lowest corner is shared[0..2], its corners' gradients hashed into h, the cell within 2^31
 * (near) or not: v, g and hs, and far[i] where the lane, among `want`, is 2^31 cells out.  (g and
 * shared are constants where it is inlined: each combination its own loop, which vectorises.) */
ALWAYS void perlin_run(int i0, int i1, const double *cx, const double *cy, const double *cz, const int *seeds,
                       const uint32_t *hashed, int per_lane, int so, const unsigned char *want, double *v,
                       double g[3][ISF_LANES], double hs[6][ISF_LANES], const double *shared, const uint32_t *sh,
                       int snear, unsigned char *far) {
    for (int i = i0; i < i1; i++) {
        double t[3], gi[3], hi[6];
        uint32_t h[8];
        int near = snear;
        if (shared) {
            t[0] = cx[i] - shared[0], t[1] = cy[i] - shared[1], t[2] = cz[i] - shared[2];
        } else {
            near = perlin_lane_cell(i, cx, cy, cz, seeds, hashed, per_lane, t, h);
            sh = h;
        }
        if (g) {
            v[i] = perlin_point_hess(t, sh, gi, so ? hi : NULL);
            g[0][i] = gi[0], g[1][i] = gi[1], g[2][i] = gi[2];
            if (so)
                for (int k = 0; k < 6; k++) hs[k][i] = hi[k];
        } else {
            v[i] = perlin_point_value(t, sh);
        }
        far[i] = (unsigned char)((!near) & (want ? want[i] : 1));
    }
}
ALWAYS void perlin_lanes(int n, const double *cx, const double *cy, const double *cz, const int *seeds,
                         const uint32_t *hashed, int per_lane, int so, const unsigned char *want, double *v,
                         double g[3][ISF_LANES], double hs[6][ISF_LANES]) {
    /* (g NULL, a constant where it is inlined: the values alone, with the same doubles) */
    unsigned char far[ISF_LANES];
    int any_far = 0;
    /* Four lanes of one lattice cell and seed (a fractal sum's coarse octaves over a batch of
     * neighbouring cells: 61 % of the planet's lanes, 10 % of fbm12's) share its corners' gradients:
     * hashed once, not gathered lane by lane (the same h, so the same doubles).  The fractal sums' lanes
     * come in whole vectors (n a multiple of 4).  Which fours share is found first, in a vector loop
     * over the lanes, each against the first of its four; where none does, the lanes are taken in one
     * loop, as if there were no such fours (by fours they cost 7-14 % more there). */
    unsigned quads = 0;
    if (hashed && n % 4 == 0) {
        unsigned char same[ISF_LANES];
        for (int i = 0; i < n; i++) {
            int q = i & ~3;
            same[i] = (unsigned char)((floor(cx[i]) == floor(cx[q])) & (floor(cy[i]) == floor(cy[q])) &
                                      (floor(cz[i]) == floor(cz[q])) & (hashed[per_lane ? i : 0] == hashed[per_lane ? q : 0]));
        }
        for (int q = 0; q < n; q += 4) quads |= (unsigned)(same[q + 1] & same[q + 2] & same[q + 3]) << (q / 4);
    }
    if (quads) {
        for (int q = 0; q < n; q += 4) {
            if (quads >> (q / 4) & 1) {
                double f0[3] = {floor(cx[q]), floor(cy[q]), floor(cz[q])};
                uint32_t h[8];
                int near = perlin_hash_cell(q, f0, seeds, hashed, per_lane, h);
                perlin_run(q, q + 4, cx, cy, cz, seeds, hashed, per_lane, so, want, v, g, hs, f0, h, near, far);
            } else {
                perlin_run(q, q + 4, cx, cy, cz, seeds, hashed, per_lane, so, want, v, g, hs, NULL, NULL, 0, far);
            }
        }
        for (int i = 0; i < n; i++) any_far |= far[i];
    } else if (g) { /* (two loops, with the gradients and without, each vectorised on its own) */
        for (int i = 0; i < n; i++) {
            double t[3], gi[3], hi[6];
            uint32_t h[8];
            int near = perlin_lane_cell(i, cx, cy, cz, seeds, hashed, per_lane, t, h);
            v[i] = perlin_point_hess(t, h, gi, so ? hi : NULL);
            g[0][i] = gi[0], g[1][i] = gi[1], g[2][i] = gi[2];
            if (so)
                for (int k = 0; k < 6; k++) hs[k][i] = hi[k];
            far[i] = (unsigned char)((!near) & (want ? want[i] : 1));
            any_far |= far[i];
        }
    } else {
        for (int i = 0; i < n; i++) {
            double t[3];
            uint32_t h[8];
            int near = perlin_lane_cell(i, cx, cy, cz, seeds, hashed, per_lane, t, h);
            v[i] = perlin_point_value(t, h);
            far[i] = (unsigned char)((!near) & (want ? want[i] : 1));
            any_far |= far[i];
        }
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
    perlin_lanes(n, cx, cy, cz, &seed, NULL, 0, so, want, v, g, hs);
}
ALWAYS void perlin_points_loop(int n, const double q[3][ISF_LANES], const int *seeds, double *v, double g[3][ISF_LANES]) {
    perlin_lanes(n, q[0], q[1], q[2], seeds, NULL, 1, 0, NULL, v, g, NULL);
}
ALWAYS void perlin_values_loop(int n, const double q[3][ISF_LANES], const int *seeds, double *v) {
    perlin_lanes(n, q[0], q[1], q[2], seeds, NULL, 1, 0, NULL, v, NULL, NULL);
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
/* A fractal sum over a batch: noise.c's octave loop (fractal) with the octaves of every lane side by side.
 * A lane stops at its own octave (octave skipping: its region's radius; a level of detail: its
 * footprints), which is known before any octave is computed, so the work is a list of items, the
 * octaves each lane computes, taken ISF_LANES at a time: every step of an item in a vector loop (the
 * scale of the coordinates, the region's radius, Perlin's point function at the centres, each item with
 * its octave's seed, its mean-value form, the kind's term and its weight), then the weighted terms added
 * to their lanes' sums in the list's order, so that each lane adds its octaves in order.  A batch of a
 * few lanes fills the vectors with their octaves (one lane of 14 octaves: 4 vectors, not 14 scalar
 * steps); a batch of whole vectors (4, 8, 12 or 16 lanes) goes octave by octave, each octave's lanes as
 * they lie (gathering them cost more), and in other batches a run of whole vectors of one octave's lanes
 * is read as it lies too.  The list
 * holds, octave by octave and lane by lane within one, first each lane's octaves before the first whose
 * region is in the second-order form's range (roughly: its radius times the frequency), then the rest,
 * so that the Hessians, computed for a whole vector, are computed where they are wanted.  Every item
 * computes what the octave loop would compute for it, so a lane gets the same doubles whatever its batch
 * holds; a lane where a lane form does not hold is computed by the rule alone (isf_raa_fractal), so
 * every lane gets the rule's doubles. */
/* The most octaves the batch form takes (the language's most, compiler/lower.cpp); the rule takes more,
 * lane by lane. */
#define FRACTAL_MAX_OCTAVES 64
typedef struct fractal_work {
    int want_so, seed;
    const double *freqs, *amps;
    const uint32_t *hashed; /* (perlin_seed of octave o's seed) */
    unsigned char *ok;
    isf_raa_lanes *sum;
} fractal_work;
/* acc = s + t, one octave's weighted term added to a lane's sum (plain: both neutral, the sum's affine part
 * alone); whether the lane form holds */
ALWAYS int add_term(isf_raa *acc, const isf_raa *s, const isf_raa *t, int plain) {
    if (!plain) return add_lane(acc, s, t);
    add_affine(acc, s, t);
    return !top_in(s);
}
/* Items li[j] (lanes) and lo[j] (octaves), j < m, of the list; contig: lanes li[0] + j of octave lo[0], j < m,
 * those of the bits of act (the others computed, not kept). */
ALWAYS void fractal_items(const fractal_work *fw, int kind, int plain, CLANES(x), CLANES(y), CLANES(w), const int *li,
                          const int *lo, int m, int contig, unsigned act) {
    isf_raa_lanes *restrict sum = fw->sum;
    unsigned char *restrict ok = fw->ok;
    int mv = (m + 3) / 4 * 4; /* (vector_lanes(m), m <= ISF_LANES: a multiple of 4 the compiler sees) */
    isf_raa_lanes q[3], wts;
    double rq[ISF_LANES], v[ISF_LANES], g[3][ISF_LANES], hs[6][ISF_LANES];
    unsigned char fine[ISF_LANES], live[ISF_LANES];
    int seeds[ISF_LANES];
    uint32_t hashed[ISF_LANES];
    for (int j = 0; j < mv; j++) { /* (the items from m on are item 0 again, or the next lanes: not kept) */
        int i = contig ? li[0] + j : li[j];
        double freq = fw->freqs[contig ? lo[0] : lo[j]];
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), qa, qb, qc;
        int fj;
        if (plain) { /* (every coordinate neutral: the scale rule's plain case, what its lane form gives) */
            scale_plain(&qa, &a, freq);
            scale_plain(&qb, &b, freq);
            scale_plain(&qc, &c, freq);
            fj = fabs(freq) < INFINITY;
        } else {
            fj = scale_lane(&qa, &a, freq) & scale_lane(&qb, &b, freq) & scale_lane(&qc, &c, freq);
        }
        fj &= affine_ok(&qa) & affine_ok(&qb) & affine_ok(&qc);
        fine[j] = (unsigned char)fj;
        live[j] = (unsigned char)(fj & ok[i] & (contig ? (int)(act >> j) & 1 : j < m));
        isf_raa qs[3] = {qa, qb, qc};
        rq[j] = region_radius(qs);
        put(&q[0], j, &qa);
        put(&q[1], j, &qb);
        put(&q[2], j, &qc);
        seeds[j] = fw->seed + (contig ? lo[0] : lo[j]);
        hashed[j] = fw->hashed[contig ? lo[0] : lo[j]];
    }
    /* Perlin's point function at the centres, the Hessians where an item's region is in the second-order
     * form's range (every item's else) */
    int so = fw->want_so && some_second_order(mv, rq);
    perlin_lanes(mv, q[0].c, q[1].c, q[2].c, seeds, hashed, !contig, so, live, v, g, hs);
    for (int j = 0; j < mv; j++) {
        isf_raa qs[3] = {get(&q[0], j), get(&q[1], j), get(&q[2], j)}, nn, wt;
        lane_mean_value(&nn, qs, j, rq, v, g, hs, so);
        /* the term: n, |n| (turbulence) or (1 - |n|)^2 (ridged) */
        isf_raa an, one, d, term = nn;
        int fj = fine[j];
        if (kind != ISF_FRACTAL_FBM) { /* (a constant in each kind's loop) */
            fj &= abs_lane(&an, &nn);
            term = an;
        }
        if (kind == ISF_FRACTAL_RIDGED) {
            set_exact(&one, 1.0); /* (isf_raa_const of 1) */
            fj &= sub_lane(&d, &one, &an);
            fj &= square_lane(&term, &d);
        }
        double amp = fw->amps[contig ? lo[0] : lo[j]];
        if (plain) { /* (fbm of neutral coordinates: the mean-value form, the terms and the sum are neutral) */
            scale_plain(&wt, &term, amp);
            fj &= (fabs(amp) < INFINITY) & (!top_in(&term)) & (!top_in(&wt));
        } else {
            fj &= scale_lane(&wt, &term, amp);
        }
        if (contig) { /* (one octave: the sum here, the lanes not in act left as they are) */
            int i = li[0] + j, on = (int)(act >> j) & 1;
            isf_raa s = get(sum, i), acc, r;
            fj &= add_term(&acc, &s, &wt, plain);
            ok[i] &= (unsigned char)(fj | !on);
            select_raa(&r, on, &acc, &s);
            put(sum, i, &r);
        }
        fine[j] = (unsigned char)fj;
        put(&wts, j, &wt);
    }
    if (contig) return;
    /* the sums, run by run: a run is consecutive lanes of one octave (distinct lanes: a vector loop) */
    for (int j0 = 0; j0 < m;) {
        int j1 = j0 + 1;
        while (j1 < m && lo[j1] == lo[j0] && li[j1] == li[j1 - 1] + 1) j1++;
        int i0 = li[j0], len = j1 - j0;
        for (int k = 0; k < len; k++) {
            isf_raa s = get(sum, i0 + k), t = get(&wts, j0 + k), acc;
            int fk = fine[j0 + k] & add_term(&acc, &s, &t, plain);
            ok[i0 + k] &= (unsigned char)fk;
            put(sum, i0 + k, &acc);
        }
        j0 = j1;
    }
}
ALWAYS void fractal_kind_loop(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), CLANES(f), int kind, int plain,
                              int octaves, double lacunarity, double gain, int seed, int skip) {
    unsigned char ok[ISF_LANES];
    int stop[ISF_LANES], from_so[ISF_LANES];
    double flo[ISF_LANES], fhi[ISF_LANES];
    isf_raa_lanes sum;
    int want_so = isf__second_order(); /* (the second-order form: the Hessians at the centres) */
    /* octave o's frequency and amplitude, by the octave loop's products */
    double freqs[FRACTAL_MAX_OCTAVES], amps[FRACTAL_MAX_OCTAVES];
    uint32_t hashed[FRACTAL_MAX_OCTAVES];
    {
        double amp = 1, freq = 1;
        for (int o = 0; o < octaves; o++) {
            freqs[o] = freq, amps[o] = amp;
            amp *= gain;
            freq *= lacunarity;
        }
    }
    double rin[ISF_LANES];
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
        from_so[i] = octaves;
        set_exact(&s, 0.0); /* (isf_raa_const of 0) */
        put(&sum, i, &s);
    }
    for (int i = n; i < ISF_LANES; i++) { /* (the lanes a whole vector computes past n: defined, not kept) */
        isf_raa s;
        set_exact(&s, 0.0);
        put(&sum, i, &s);
        ok[i] = 0;
    }
    /* octave skipping: each lane stops at the first octave its region's radius stops at; from_so: the
     * first octave that will likely want its Hessian */
    int last = 0; /* (the most octaves a lane computes) */
    for (int o = 0; o < octaves; o++) {
        int any = 0;
        for (int i = 0; i < n; i++) {
            int was = stop[i] > o;
            stop[i] = was && octave_stops(skip, rin[i], freqs[o], want_so) ? o : stop[i];
            int act = stop[i] > o;
            from_so[i] = act && from_so[i] > o && want_so && second_order_helps(rin[i] * freqs[o]) ? o : from_so[i];
            any |= act;
        }
        if (!any) break;
        last = o + 1;
    }
    for (int i = 0; i < n; i++) from_so[i] = from_so[i] < stop[i] ? from_so[i] : stop[i];
    for (int o = 0; o < last; o++) hashed[o] = perlin_seed(seed + o);
    fractal_work fw = {want_so, seed, freqs, amps, hashed, ok, &sum};
    /* the list, ISF_LANES items at a time (part 0: the octaves before from_so, part 1: the rest); mask:
     * the lanes of octave o of the part not yet taken; where they are whole vectors of consecutive lanes,
     * they are read as they lie, not gathered. */
    int first = 0, rest = 0;
    for (int i = 0; i < n; i++) first |= from_so[i] > 0, rest |= from_so[i] < stop[i];
    int part = first ? 0 : 1, o = -1;
    unsigned mask = 0;
    /* (a batch of whole vectors goes octave by octave, each octave's lanes as they lie, the lanes that
     * stopped computed and not kept: that costs less than gathering them) */
    int by_octave = n % 4 == 0, oo = 0;
    for (;;) {
        int li[ISF_LANES], lo[ISF_LANES], m = 0;
        unsigned act = 0;
        if (by_octave) {
            if (oo == last) break;
            for (int i = 0; i < n; i++) act |= (unsigned)(oo < stop[i]) << i;
            li[0] = 0, lo[0] = oo++, m = n;
        } else {
            while (m < ISF_LANES) {
                while (!mask && part < 2) {
                    if (++o == last) o = 0, part = part || !rest ? 2 : 1;
                    if (part == 2) break;
                    for (int i = 0; i < n; i++) mask |= (unsigned)(o < stop[i] && (o < from_so[i]) == !part) << i;
                }
                if (!mask) break;
                int at = __builtin_ctz(mask), run = __builtin_ctz(~(mask >> at));
                if (m == 0 && run % 4 == 0 && mask >> at >> run == 0) { /* (whole vectors of one octave's lanes) */
                    li[0] = at, lo[0] = o, m = run, act = mask >> at;
                    mask = 0;
                    break;
                }
                li[m] = at, lo[m] = o, m++;
                mask &= mask - 1;
            }
            if (!m) break;
        }
        /* (lanes li[0] + j of one octave: read as a vector; the items from m on may be the next lanes) */
        int contig = act != 0;
        if (!contig) { /* (packed items that happen to be consecutive lanes of one octave) */
            contig = li[0] + vector_lanes(m) <= vector_lanes(n);
            for (int j = 1; j < m; j++) contig &= (lo[j] == lo[0]) & (li[j] == li[0] + j);
            if (contig) act = (1u << m) - 1;
        }
        if (contig) {
            fractal_items(&fw, kind, plain, x, y, w, li, lo, m, 1, act);
        } else {
            for (int j = m; j < vector_lanes(m); j++) li[j] = li[0], lo[j] = lo[0]; /* (whole vectors) */
            fractal_items(&fw, kind, plain, x, y, w, li, lo, m, 0, act);
        }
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
                if (f) isf__fractal_tail_lod(&r, kind, stop[i], octaves, amps[stop[i]], freqs[stop[i]], lacunarity, gain, flo[i], fhi[i]);
                else isf__fractal_tail(&r, kind, stop[i], octaves, amps[stop[i]], gain);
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
    if (known && octaves >= 1 && octaves <= FRACTAL_MAX_OCTAVES) {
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
    if (known && octaves >= 1 && octaves <= FRACTAL_MAX_OCTAVES) {
        /* every lane's footprints keep every octave (no level of detail, among others: F about 0): the
         * sums without a cut (the same doubles as the rule, which finds the same from the hull) */
        double top = isf__lod_top_frequency(octaves, lacunarity);
        int all = 1;
        for (int i = 0; i < n; i++) {
            isf_raa fi = get(f, i);
            double lo, hi;
            lod_footprints(&fi, top, &lo, &hi); /* (as the rule judges them) */
            all &= isf__lod_keeps_all(top, lo, hi);
        }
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
