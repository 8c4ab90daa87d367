/*
 * The refiners of a step (docs/renderer.md, "Threads").  Refiner 0 runs on the thread that calls
 * isf_renderer_step, the others on threads of their own, started with the renderer and parked between
 * steps: a step wakes them and waits until every one has ended its part, so that between steps (when
 * snapshots, stats and picks run) nothing else runs.  (Threads started for every step, as before, cost
 * their creation each step, 100 times a second in the preview; and a thread cannot start while another
 * loads a library with dlopen, which holds the loader's TLS lock throughout: isfc loading OpenImageIO
 * beside a render stalled it by 0.3 s.)
 *
 * Progressive: every refiner takes the cell of largest <f> from its own queue and refines it, pushing
 * the children into its own queue.  The image ends the same whoever refines a cell: a cell's subtree
 * depends only on the cell, and the cells in the queues cover disjoint parts of the image.  A refiner
 * whose queue is empty takes about half of the fullest queue (queue.c); one whose top lies far below
 * another's (STEAL_RATIO) takes half of that one, so that all refine where <f> is largest, as one queue
 * would (the preview sharpens there first).  A refiner that finds nothing waits; when all wait and
 * every queue is empty, the image is complete.
 *
 * The ray caster and the reference: the refiners take pixels one at a time from a shared counter.
 *
 * Budgets: the iterations of a step are counted across refiners (each reserves them, in blocks, before
 * it starts them, so a step does exactly what it was given); the time and the cancel flag are looked at
 * every 64 iterations.
 */
#include "render_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define STEAL_RATIO 16.0f /* a refiner takes from another whose top <f> is this many times its own */
#define CHECK_EVERY 64     /* iterations between looks at the clock, the cancel flag and the others' tops */

int worker_init(isf_renderer *r, worker *w, int id) {
    memset(w, 0, sizeof *w);
    w->r = r;
    w->id = id;
    pthread_mutex_init(&w->mu, NULL);
    atomic_init(&w->queued, 0);
    atomic_init(&w->top_bits, 0);
    if (r->batched && !(w->pend = malloc(LEAF_PENDING * sizeof *w->pend))) return -1;
    if (r->plain_specs && !(w->plain_decided = malloc(isf_specs_nchoices(r->plain_specs)))) return -1;
    if (r->prune) {
        uint64_t bytes = (r->opt.max_spec_bytes ? r->opt.max_spec_bytes : (64ull << 20)) / (uint64_t)r->nworkers;
        if (bytes < 4096) bytes = 4096;
        w->specs = isf_specs_create(r->prune, bytes);
        w->decided = calloc(r->prune->nchoices, 1); /* ISF_CHOICE_BOTH */
        if (r->raa_batch_spec && (!(w->dec_lanes = calloc((size_t)r->prune->nchoices * ISF_LANES, 1)) ||
                                  !(w->dec_which = malloc((size_t)r->prune->nchoices * sizeof *w->dec_which))))
            return -1;
        w->max_tnodes = bytes / sizeof(tnode);
        if (w->max_tnodes < 1) w->max_tnodes = 1;
        if (w->max_tnodes > UINT32_MAX - 1) w->max_tnodes = UINT32_MAX - 1;
        w->tchunks = calloc((w->max_tnodes + TNODE_CHUNK - 1) / TNODE_CHUNK, sizeof *w->tchunks);
        if (!w->specs || !w->decided || !w->tchunks) return -1;
        tnode_push(w, UINT32_MAX, 0, 0, 0); /* node 0: the root's block, no ancestor */
        if (w->ntnodes != 1) return -1;
    }
    return 0;
}

void worker_free(worker *w) {
    queue_free(w);
    isf_specs_destroy(w->specs);
    free(w->decided);
    free(w->plain_decided);
    free(w->dec_lanes);
    free(w->dec_which);
    free(w->pend);
    free(w->bands);
    for (size_t i = 0; i < w->ntchunks; i++) free(w->tchunks[i]);
    free(w->tchunks);
    pthread_mutex_destroy(&w->mu);
}

/* Wakes the refiners that wait in find_work, to look again (under pool_mu: none misses it). */
static void wake_all(isf_renderer *r) {
    pthread_mutex_lock(&r->pool_mu);
    pthread_cond_broadcast(&r->pool_cv);
    pthread_mutex_unlock(&r->pool_mu);
}

/* Ends the step for why (the first reason given wins) and wakes the refiners that wait. */
static void set_stop(isf_renderer *r, int why) {
    int none = STOP_NONE;
    atomic_compare_exchange_strong(&r->stop, &none, why);
    if (r->nworkers > 1) wake_all(r);
}

static int stopped(isf_renderer *r) { return atomic_load_explicit(&r->stop, memory_order_acquire) != STOP_NONE; }

/* Whether the step's iterations are all reserved. */
static int budget_spent(isf_renderer *r) {
    return r->step_budget && atomic_load(&r->step_iterations) >= r->step_budget;
}

/* Reserves one iteration of the step's budget for w; 0 when it is spent (w then stops; the others use
 * what they hold).  Several refiners reserve in blocks (a shared counter written every iteration costs
 * more than the cheapest cells' tests): up to 64, fewer as the budget runs out, so that a step does
 * exactly its budget; a single refiner takes it all at once. */
static int reserve(worker *w) {
    isf_renderer *r = w->r;
    if (!r->step_budget) return 1;
    if (w->iterations_left) {
        w->iterations_left--;
        return 1;
    }
    uint64_t used = atomic_load(&r->step_iterations);
    if (used >= r->step_budget) return 0;
    uint64_t want = r->step_budget - used; /* a single refiner: all of it */
    if (r->nworkers > 1) {
        want /= 4 * (uint64_t)r->nworkers;
        want = want < 1 ? 1 : want > 64 ? 64 : want;
    }
    uint64_t k = atomic_fetch_add(&r->step_iterations, want);
    if (k >= r->step_budget) {
        atomic_fetch_sub(&r->step_iterations, want);
        return 0;
    }
    uint64_t got = r->step_budget - k < want ? r->step_budget - k : want;
    if (got < want) atomic_fetch_sub(&r->step_iterations, want - got);
    w->iterations_left = got - 1;
    return 1;
}

/* The clock and the cancel flag, every CHECK_EVERY iterations of a refiner. */
static int look_up(isf_renderer *r, uint64_t n) {
    if ((n % CHECK_EVERY) != 0) return 0;
    if (atomic_load(&r->cancel)) {
        set_stop(r, STOP_CANCEL);
        return 1;
    }
    if (r->step_deadline > 0 && now_seconds() >= r->step_deadline) {
        set_stop(r, STOP_BUDGET);
        return 1;
    }
    return 0;
}

static float top_of(const worker *w) {
    unsigned u = atomic_load_explicit(&w->top_bits, memory_order_relaxed);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* The other refiner with the most queued cells (NULL: none has any). */
static worker *fullest(worker *w) {
    isf_renderer *r = w->r;
    worker *best = NULL;
    size_t most = 0;
    for (int i = 0; i < r->nworkers; i++) {
        size_t q = atomic_load(&r->w[i].queued);
        if (i != w->id && q > most) most = q, best = &r->w[i];
    }
    return best;
}

/* Whether w can do no more of the step: it was stopped, or the budget is spent and w holds none. */
static int over(const worker *w) { return stopped(w->r) || (budget_spent(w->r) && !w->iterations_left); }

/* w's queue is empty: takes cells from the fullest queue, or waits until a queue has some.  Returns 1
 * when w has cells to refine, 0 when the step ends for it.  When every refiner still running waits and
 * nothing is queued (each published its empty queue before it came to wait, under pool_mu), the
 * image is complete. */
static int find_work(worker *w) {
    isf_renderer *r = w->r;
    while (!over(w)) {
        worker *v = fullest(w);
        if (v && steal_from(w, v)) return 1;
        pthread_mutex_lock(&r->pool_mu);
        atomic_fetch_add(&r->idle, 1);
        while (!over(w) && !fullest(w)) {
            if (atomic_load(&r->idle) == atomic_load(&r->active)) {
                int none = STOP_NONE;
                atomic_compare_exchange_strong(&r->stop, &none, STOP_DONE);
                pthread_cond_broadcast(&r->pool_cv);
                break;
            }
            pthread_cond_wait(&r->pool_cv, &r->pool_mu);
        }
        atomic_fetch_sub(&r->idle, 1);
        pthread_mutex_unlock(&r->pool_mu);
    }
    return 0;
}

/* Every CHECK_EVERY iterations: when another's top <f> is STEAL_RATIO times w's, w takes half of it. */
static void share_priority(worker *w) {
    isf_renderer *r = w->r;
    float mine = top_of(w), best = 0;
    worker *v = NULL;
    for (int i = 0; i < r->nworkers; i++) {
        float t = top_of(&r->w[i]);
        if (i != w->id && t > best && atomic_load(&r->w[i].queued) >= 2) best = t, v = &r->w[i];
    }
    if (v && best > STEAL_RATIO * mine) steal_from(w, v);
}

/* The top-of-queue variance every variance_every iterations (k: the iteration's number, counted over
 * all steps), before iteration k takes c: c's (the single queue's top), or the largest of c's and the
 * other refiners' tops. */
static void record_curve(worker *w, uint64_t k, const cell *c) {
    isf_renderer *r = w->r;
    uint64_t every = r->opt.variance_every;
    if (!every || k % every != 0) return;
    float top = c->var;
    if (r->nworkers > 1) {
        for (int i = 0; i < r->nworkers; i++) {
            float t = top_of(&r->w[i]);
            if (t > top) top = t;
        }
        pthread_mutex_lock(&r->curve_mu);
    }
    if (r->curve_n == r->curve_cap) {
        size_t cap = r->curve_cap ? 2 * r->curve_cap : 256;
        float *f = realloc(r->curve, cap * sizeof *f);
        if (f) r->curve = f, r->curve_cap = cap;
    }
    if (r->curve_n < r->curve_cap) r->curve[r->curve_n++] = top;
    if (r->nworkers > 1) pthread_mutex_unlock(&r->curve_mu);
}

static void progressive(worker *w) {
    isf_renderer *r = w->r;
    int many = r->nworkers > 1;
    uint64_t n = 0;
    int batch = r->batched ? BATCH_CELLS : 1;
    while (!stopped(r)) {
        if (!reserve(w)) break;
        cell c[BATCH_CELLS];
        if (!queue_pop(w, &c[0])) {
            w->iterations_left++; /* (the reserved iteration is not done: keep it) */
            if (!many) {
                set_stop(r, STOP_DONE);
                break;
            }
            if (!find_work(w)) break;
            continue;
        }
        /* with a batched kernel, the cells at the top of the queue together, an iteration each */
        int nc = 1;
        while (nc < batch && reserve(w)) {
            if (!queue_pop(w, &c[nc])) {
                w->iterations_left++;
                break;
            }
            nc++;
        }
        if (!many && r->nrecords >= r->compact_at) compact_records(r); /* (several: rec_new stops the step) */
        for (int i = 0; i < nc && r->opt.variance_every; i++)
            record_curve(w, many ? atomic_fetch_add(&r->curve_iterations, 1) : r->st.iterations + w->c.iterations + (uint64_t)i,
                         &c[i]);
        if (batch > 1) iterate_batch(w, c, nc);
        else iterate(w, c[0]);
        int out = 0;
        for (int i = 0; i < nc; i++) {
            n++;
            out |= look_up(r, n);
            if (many) {
                if (atomic_load_explicit(&r->idle, memory_order_relaxed) > 0 && atomic_load(&w->queued) > 0) wake_all(r);
                if (n % CHECK_EVERY == 0) share_priority(w);
            }
        }
        if (out) break;
    }
}

static void raycast(worker *w) {
    isf_renderer *r = w->r;
    uint64_t npix = (uint64_t)r->cam.width * (uint64_t)r->cam.height, n = 0;
    /* with a batched kernel, up to RAY_BATCH consecutive pixels together, an iteration each */
    int batch = r->batched ? RAY_BATCH : 1;
    while (!stopped(r)) {
        if (!reserve(w)) break;
        int k = 1;
        while (k < batch && reserve(w)) k++;
        uint64_t p = atomic_load(&r->ray_next);
        while (p < npix && !atomic_compare_exchange_weak(&r->ray_next, &p, p + (uint64_t)k)) {
        }
        if (p >= npix) {
            w->iterations_left += (uint64_t)k; /* (reserved, not done: kept) */
            set_stop(r, STOP_DONE);
            break;
        }
        if (p + (uint64_t)k > npix) {
            w->iterations_left += p + (uint64_t)k - npix;
            k = (int)(npix - p);
        }
        cast_rays(w, p, k);
        w->c.iterations += (uint64_t)k;
        int out = 0;
        for (int q = 0; q < k; q++) out |= look_up(r, ++n);
        if (out) break;
    }
}

static void work(worker *w) {
    isf_renderer *r = w->r;
    if (r->opt.method == ISF_METHOD_PROGRESSIVE)
        progressive(w);
    else
        raycast(w);
    if (r->nworkers > 1) {
        /* one fewer to wait for: those that wait look again (is everything done?) */
        atomic_fetch_sub(&r->active, 1);
        wake_all(r);
    }
}

/* A refiner's thread: each generation (step) it runs its part, then says so; until gang_quit. */
static void *worker_main(void *p) {
    worker *w = p;
    isf_renderer *r = w->r;
    uint64_t seen = 0;
    pthread_mutex_lock(&r->gang_mu);
    for (;;) {
        while (r->gang_gen == seen && !r->gang_quit) pthread_cond_wait(&r->gang_go, &r->gang_mu);
        if (r->gang_quit) break;
        seen = r->gang_gen;
        pthread_mutex_unlock(&r->gang_mu);
        work(w);
        pthread_mutex_lock(&r->gang_mu);
        if (--r->gang_busy == 0) pthread_cond_signal(&r->gang_end);
    }
    pthread_mutex_unlock(&r->gang_mu);
    return NULL;
}

void gang_start(isf_renderer *r) {
    for (int i = 1; i < r->nworkers; i++)
        /* a refiner whose thread cannot start leaves its queue to the others (they take it) */
        r->w[i].started = pthread_create(&r->w[i].thread, NULL, worker_main, &r->w[i]) == 0;
    r->gang_made = 1;
}

void gang_stop(isf_renderer *r) {
    if (!r->gang_made) return;
    pthread_mutex_lock(&r->gang_mu);
    r->gang_quit = 1;
    pthread_cond_broadcast(&r->gang_go);
    pthread_mutex_unlock(&r->gang_mu);
    for (int i = 1; i < r->nworkers; i++)
        if (r->w[i].started) pthread_join(r->w[i].thread, NULL);
    r->gang_made = 0;
}

int run_workers(isf_renderer *r) {
    if (r->empty) return STOP_DONE;
    for (int i = 0; i < r->nworkers; i++) r->w[i].iterations_left = 0;
    int running = 0;
    for (int i = 1; i < r->nworkers; i++) running += r->w[i].started;
    atomic_store(&r->active, 1 + running);
    pthread_mutex_lock(&r->gang_mu);
    r->gang_busy = running;
    r->gang_gen++;
    pthread_cond_broadcast(&r->gang_go);
    pthread_mutex_unlock(&r->gang_mu);
    work(&r->w[0]);
    pthread_mutex_lock(&r->gang_mu);
    while (r->gang_busy > 0) pthread_cond_wait(&r->gang_end, &r->gang_mu);
    pthread_mutex_unlock(&r->gang_mu);
    return atomic_load(&r->stop);
}
