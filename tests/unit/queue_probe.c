/*
 * The refiners' queue (runtime/queue.c) seen from C, for tests/unit/queue_test.cpp: the internal
 * header is C11 (atomics), so the probes are C and the test calls them.
 */
#include "render_internal.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* a renderer with only what the queue uses: nworkers refiners, no pruning */
static isf_renderer *bare(int nworkers, size_t max_queue) {
    isf_renderer *r = aligned_alloc(_Alignof(isf_renderer), sizeof *r);
    if (!r) return NULL;
    memset(r, 0, sizeof *r);
    r->nworkers = nworkers;
    r->root_spec = PLAIN;
    r->max_queue = max_queue;
    r->w = aligned_alloc(_Alignof(worker), (size_t)nworkers * sizeof *r->w);
    for (int i = 0; i < nworkers; i++) {
        worker_init(r, &r->w[i], i);
        r->w[i].max_cells = max_queue / (size_t)nworkers;
    }
    return r;
}

static void unbare(isf_renderer *r) {
    for (int i = 0; i < r->nworkers; i++) worker_free(&r->w[i]);
    free(r->w);
    free(r);
}

/* a failure: why, and 1 */
static int fail(char *why, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(char *why, size_t len, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, len, fmt, ap);
    va_end(ap);
    return 1;
}

static uint64_t next(uint64_t *s) {
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return *s >> 11;
}

/* A variance: mostly over many octaves, some 0, subnormal, infinite or NaN. */
static float variance(uint64_t *s) {
    switch (next(s) % 16) {
    case 0: return 0.0f;
    case 1: return 1e-40f;
    case 2: return INFINITY;
    case 3: return NAN;
    default: return (float)ldexp(1.0 + (double)(next(s) % 1000) / 1000.0, (int)(next(s) % 80) - 40);
    }
}

/* the order of the buckets: NaN first, then <f>; everything below the smallest normal float (0 and
 * the subnormals) shares the lowest bucket */
static double rank(float v) { return isnan(v) ? INFINITY : v < FLT_MIN ? 0.0 : (double)v; }

/* Pushes n cells (index = their number) and takes them all: every cell comes out once, each of the
 * largest <f> left to within a factor 1.25 (a bucket spans 2^e [1 + q/4, 1 + (q + 1)/4)).  Returns 0, or
 * -1 with why. */
int isf_test_queue_order(uint64_t seed, int n, char *why, size_t len) {
    isf_renderer *r = bare(1, (size_t)n);
    if (!r) return fail(why, len, "out of memory"), -1;
    worker *w = &r->w[0];
    uint64_t s = seed;
    float *vars = malloc((size_t)n * sizeof *vars);
    char *seen = calloc((size_t)n, 1);
    int bad = 0;
    for (int i = 0; i < n; i++) {
        cell c = {0};
        c.var = vars[i] = variance(&s);
        c.index = (uint64_t)i;
        queue_push(w, &c);
    }
    if (w->ncells != (size_t)n) bad = fail(why, len, "%zu cells queued of %d", w->ncells, n);
    for (int k = 0; k < n && !bad; k++) {
        cell c;
        if (!queue_pop(w, &c)) {
            bad = fail(why, len, "empty after %d of %d", k, n);
            break;
        }
        int i = (int)c.index;
        if (i < 0 || i >= n || seen[i]) {
            bad = fail(why, len, "cell %d taken twice or unknown", i);
            break;
        }
        seen[i] = 1;
        double most = -1;
        for (int j = 0; j < n; j++)
            if (!seen[j] && rank(vars[j]) > most) most = rank(vars[j]);
        double got = rank(c.var);
        if (most >= 0 && !(got == most || (isfinite(most) && got * 1.25 >= most) ||
                           (most == 0 && got == 0)))
            bad = fail(why, len, "took <f> %g while %g was queued", got, most);
    }
    cell c;
    if (!bad && queue_pop(w, &c)) bad = fail(why, len, "a cell left after all were taken");
    free(vars);
    free(seen);
    unbare(r);
    return bad ? -1 : 0;
}

/* Pushes n cells into refiner 0 of 2, lets refiner 1 steal, and takes both queues: between them every
 * cell once, about half each, the top left with refiner 0.  Returns 0, or -1 with why. */
int isf_test_queue_steal(uint64_t seed, int n, char *why, size_t len) {
    isf_renderer *r = bare(2, 2 * (size_t)n);
    if (!r) return fail(why, len, "out of memory"), -1;
    uint64_t s = seed;
    char *seen = calloc((size_t)n, 1);
    float top = -1;
    for (int i = 0; i < n; i++) {
        cell c = {0};
        c.var = variance(&s);
        if (isnan(c.var)) c.var = 1.0f;
        if (c.var > top) top = c.var;
        c.index = (uint64_t)i;
        queue_push(&r->w[0], &c);
    }
    size_t moved = steal_from(&r->w[1], &r->w[0]);
    int bad = 0;
    size_t want = n == 1 ? 1 : (size_t)n / 2;
    if (moved != want) bad = fail(why, len, "%zu cells moved of %d (want %zu)", moved, n, want);
    if (!bad && r->w[0].ncells + r->w[1].ncells != (size_t)n)
        bad = fail(why, len, "%zu + %zu cells left of %d", r->w[0].ncells, r->w[1].ncells, n);
    if (!bad && n > 1 && !(queue_top(&r->w[0]) * 1.25f >= top))
        bad = fail(why, len, "refiner 0's top %g, the largest %g", queue_top(&r->w[0]), top);
    for (int q = 0; q < 2 && !bad; q++) {
        cell c;
        while (queue_pop(&r->w[q], &c)) {
            if (c.index >= (uint64_t)n || seen[c.index]) {
                bad = fail(why, len, "cell %llu twice or unknown", (unsigned long long)c.index);
                break;
            }
            seen[c.index] = 1;
        }
    }
    for (int i = 0; i < n && !bad; i++)
        if (!seen[i]) bad = fail(why, len, "cell %d lost", i);
    free(seen);
    unbare(r);
    return bad ? -1 : 0;
}
