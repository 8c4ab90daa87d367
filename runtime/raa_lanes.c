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
#include "raa_rules.h"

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

#define UNARY_LANES(name)                                                                                         \
    ALWAYS void name##_loop(int n, LANES(z), CLANES(x)) {                                                          \
        unsigned char left[ISF_LANES];                                                                             \
        int any = 0;                                                                                               \
        for (int i = 0; i < n; i++) {                                                                              \
            isf_raa a = get(x, i), r;                                                                              \
            int ok = name##_lane(&r, &a);                                                                          \
            put(z, i, &r);                                                                                         \
            left[i] = (unsigned char)!ok;                                                                          \
            any |= !ok;                                                                                            \
        }                                                                                                          \
        if (any)                                                                                                   \
            for (int i = 0; i < n; i++)                                                                            \
                if (left[i]) {                                                                                     \
                    isf_raa a = get(x, i), r;                                                                      \
                    isf_raa_##name(&r, &a);                                                                        \
                    put(z, i, &r);                                                                                 \
                }                                                                                                  \
    }                                                                                                              \
    DISPATCH(void, name, (int n, LANES(z), CLANES(x)), (n, z, x))

#define BINARY_LANES(name)                                                                                        \
    ALWAYS void name##_loop(int n, LANES(z), CLANES(x), CLANES(y)) {                                               \
        unsigned char left[ISF_LANES];                                                                             \
        int any = 0;                                                                                               \
        for (int i = 0; i < n; i++) {                                                                              \
            isf_raa a = get(x, i), b = get(y, i), r;                                                               \
            int ok = name##_lane(&r, &a, &b);                                                                      \
            put(z, i, &r);                                                                                         \
            left[i] = (unsigned char)!ok;                                                                          \
            any |= !ok;                                                                                            \
        }                                                                                                          \
        if (any)                                                                                                   \
            for (int i = 0; i < n; i++)                                                                            \
                if (left[i]) {                                                                                     \
                    isf_raa a = get(x, i), b = get(y, i), r;                                                       \
                    isf_raa_##name(&r, &a, &b);                                                                    \
                    put(z, i, &r);                                                                                 \
                }                                                                                                  \
    }                                                                                                              \
    DISPATCH(void, name, (int n, LANES(z), CLANES(x), CLANES(y)), (n, z, x, y))

BINARY_LANES(add)
BINARY_LANES(sub)
BINARY_LANES(mul)
UNARY_LANES(neg)
UNARY_LANES(square)
UNARY_LANES(sqrt)

ALWAYS void scale_loop(int n, LANES(z), CLANES(x), double c) {
    unsigned char left[ISF_LANES];
    int any = 0;
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), r;
        int ok = scale_lane(&r, &a, c);
        put(z, i, &r);
        left[i] = (unsigned char)!ok;
        any |= !ok;
    }
    if (any)
        for (int i = 0; i < n; i++)
            if (left[i]) {
                isf_raa a = get(x, i), r;
                isf_raa_scale(&r, &a, c);
                put(z, i, &r);
            }
}
DISPATCH(void, scale, (int n, LANES(z), CLANES(x), double c), (n, z, x, c))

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
BINARY_EACH(min)
BINARY_EACH(max)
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
UNARY_EACH(abs)
UNARY_EACH(floor)
UNARY_EACH(fract)
UNARY_EACH(not)
UNARY_EACH(var)

void isf_raa_const_n(int n, LANES(z), double c) {
    isf_raa r;
    isf_raa_const(&r, c);
    for (int i = 0; i < n; i++) put(z, i, &r);
}
void isf_raa_exact_n(int n, LANES(z), double c) {
    isf_raa r = {c, 0.0, 0.0, 0.0, 0.0, c, c};
    for (int i = 0; i < n; i++) put(z, i, &r);
}
void isf_raa_divc_n(int n, LANES(z), CLANES(x), double c) {
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), r;
        isf_raa_divc(&r, &a, c);
        put(z, i, &r);
    }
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
#define SPEC2(name)                                                                                               \
    int isf_raa_##name##_spec_n(int n, LANES(z), CLANES(x), CLANES(y), const uint8_t *state, uint8_t *decided) {    \
        int count = 0;                                                                                             \
        for (int i = 0; i < n; i++) {                                                                              \
            isf_raa a = get(x, i), b = get(y, i), r;                                                               \
            count += isf_raa_##name##_spec(&r, &a, &b, &state[i], &decided[i]);                                     \
            put(z, i, &r);                                                                                         \
        }                                                                                                          \
        return count;                                                                                              \
    }
SPEC2(min)
SPEC2(max)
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

/* ---- the noises (runtime/noise.c), lane by lane ---- */

void isf_raa_perlin_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int seed) {
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), r;
        isf_raa_perlin(&r, &a, &b, &c, seed);
        put(z, i, &r);
    }
}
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
void isf_raa_fractal_n(int n, LANES(z), CLANES(x), CLANES(y), CLANES(w), int kind, int octaves, double lacunarity,
                       double gain, int seed) {
    for (int i = 0; i < n; i++) {
        isf_raa a = get(x, i), b = get(y, i), c = get(w, i), r;
        isf_raa_fractal(&r, &a, &b, &c, kind, octaves, lacunarity, gain, seed);
        put(z, i, &r);
    }
}
