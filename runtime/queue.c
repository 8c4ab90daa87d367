/*
 * A refiner's priority queue: cells in buckets by the quantised log of <f> (four an octave: the top 10
 * bits of the float, exponent and two bits of mantissa, so the order of the buckets is the order of the
 * variances), each bucket a queue of chunks of 64 cells, first in first out.  Pushing and taking the
 * top are O(1) (a bitmap of the buckets in use finds the highest).  The cell taken is one of those with
 * the largest <f> to within a factor 1.25 (a bucket spans 2^e [1 + q/4, 1 + (q + 1)/4)); the binary
 * heap it replaced took the exact largest at O(log n), its cache misses costing 14 % of a render
 * (BENCHMARKS.md, "Threads").  The priority order changes only within a bucket, the finished image not
 * at all.
 *
 * With several refiners each has its own queue, under its own lock (taken only when there are
 * several), and a refiner whose queue runs dry, or whose top lies far below another's, takes about
 * half of that one's cells (steal_from).  Each queue keeps at most max_queue / threads cells, so all of
 * them together keep at most max_queue (with no count shared between the refiners: a shared atomic
 * written at every push costs more than the cheapest cells' tests).  Chunks emptied are kept for
 * reuse; the queue's memory is its chunks (at most one partly filled per bucket in use beyond its
 * cells).
 */
#include "render_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static unsigned float_bits(float f) {
    unsigned u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* The bucket of a variance: 0 for 0 and the subnormals (below 2^-126, so far below any pixel's worth
 * that their order does not matter), the top bucket for NaN (refined first, as a range that says
 * nothing). */
static unsigned bucket_of(float v) {
    if (isnan(v)) return QUEUE_BUCKETS - 1;
    if (!(v > 0)) return 0;
    return float_bits(v) >> 21; /* exponent and two bits of mantissa: 0 .. 1020 (inf) */
}

/* The highest bucket in use, or -1. */
static int top_bucket(const worker *w) {
    for (int i = QUEUE_BUCKETS / 64; i-- > 0;)
        if (w->used[i]) return i * 64 + 63 - __builtin_clzll(w->used[i]);
    return -1;
}

float queue_top(const worker *w) {
    int b = top_bucket(w);
    return b < 0 ? 0.0f : w->bucket[b]->c[w->bucket[b]->lo].var;
}

/* what the other refiners see of w's queue (its size and top); under w->mu */
static void publish(worker *w) {
    atomic_store_explicit(&w->queued, w->ncells, memory_order_relaxed);
    atomic_store_explicit(&w->top_bits, float_bits(queue_top(w)), memory_order_relaxed);
}

/* Pushes into w's queue without the lock (the caller has it, or is alone); 0 when it is full. */
static int push_locked(worker *w, const cell *c) {
    if (w->ncells >= w->max_cells) return 0;
    unsigned b = bucket_of(c->var);
    qchunk *t = w->tail[b];
    if (!t || t->n == QCHUNK) {
        qchunk *f = w->spare;
        if (f)
            w->spare = f->next;
        else if ((f = malloc(sizeof *f)) != NULL)
            w->nchunks++;
        else
            return 0;
        f->lo = f->n = 0;
        f->next = NULL;
        if (t)
            t->next = f;
        else {
            w->bucket[b] = f;
            w->used[b / 64] |= 1ull << (b % 64);
        }
        w->tail[b] = t = f;
    }
    t->c[t->n++] = *c;
    w->ncells++;
    if (w->ncells > w->peak_queue) w->peak_queue = w->ncells;
    return 1;
}

/* Takes the oldest cell of the top bucket without the lock; 0 when the queue is empty. */
static int pop_locked(worker *w, cell *out) {
    int b = top_bucket(w);
    if (b < 0) return 0;
    qchunk *h = w->bucket[b];
    *out = h->c[h->lo++];
    w->ncells--;
    if (h->lo == h->n) { /* empty: the last chunk of the bucket, or a full one behind which others wait */
        w->bucket[b] = h->next;
        if (!h->next) {
            w->tail[b] = NULL;
            w->used[b / 64] &= ~(1ull << (b % 64));
        }
        h->next = w->spare;
        w->spare = h;
    }
    return 1;
}

PROFILED int queue_push(worker *w, const cell *c) {
    int many = w->r->nworkers > 1;
    if (many) pthread_mutex_lock(&w->mu);
    int ok = push_locked(w, c);
    if (many) {
        publish(w);
        pthread_mutex_unlock(&w->mu);
    }
    if (ok)
        w->c.cells_pushed++;
    else
        w->c.queue_dropped++; /* full: the cell stays as it is rendered, at its coarser level */
    return ok;
}

/* Calls fn on every cell in w's queue, in place (between steps: nothing else touches the queue). */
void queue_each(worker *w, void (*fn)(worker *, cell *)) {
    for (int b = 0; b < QUEUE_BUCKETS; b++)
        for (qchunk *h = w->bucket[b]; h; h = h->next)
            for (uint32_t i = h->lo; i < h->n; i++) fn(w, &h->c[i]);
}

/* Takes a cell of the largest <f> (to within its bucket) from w's queue into *out; 0 when empty. */
PROFILED int queue_pop(worker *w, cell *out) {
    int many = w->r->nworkers > 1;
    if (many) pthread_mutex_lock(&w->mu);
    int got = pop_locked(w, out);
    if (many) {
        publish(w);
        pthread_mutex_unlock(&w->mu);
    }
    return got;
}

void queue_free(worker *w) {
    for (int b = 0; b < QUEUE_BUCKETS; b++)
        for (qchunk *h = w->bucket[b], *n; h; h = n) n = h->next, free(h);
    for (qchunk *h = w->spare, *n; h; h = n) n = h->next, free(h);
}

/* What a steal has made again in thief's tables: victim's specialisations and t-ancestry nodes, each
 * a direct-mapped cache (a miss makes the entry again: the same result). */
typedef struct {
    struct {
        uint32_t from, to;
    } spec[256], node[1024];
} steal_maps;

static uint32_t steal_spec(worker *thief, const worker *victim, steal_maps *m, uint32_t id) {
    if (id == 0 || id == PLAIN) return id;
    uint32_t slot = (id * 2654435761u) >> 24;
    if (m->spec[slot].from != id) {
        m->spec[slot].from = id;
        m->spec[slot].to = isf_specs_adopt(thief->specs, victim->specs, id);
    }
    return m->spec[slot].to;
}

/* Victim's node n and its ancestors as nodes of thief's (a chain holds at most one node a level);
 * where thief's ancestry is full, the deepest ancestor made, as tnode_push gives. */
static uint32_t steal_tnode(worker *thief, const worker *victim, steal_maps *m, uint32_t n) {
    uint32_t path[MAX_LEVEL + 2];
    int np = 0;
    uint32_t to = 0;
    while (n != 0 && n != UINT32_MAX) {
        uint32_t slot = (n * 2654435761u) >> 22;
        if (m->node[slot].from == n) {
            to = m->node[slot].to;
            break;
        }
        if (np == (int)(sizeof path / sizeof path[0])) break; /* (cannot be: levels increase down a chain) */
        path[np++] = n;
        n = tnode_at(victim, n)->parent;
    }
    while (np-- > 0) {
        const tnode *t = tnode_at(victim, path[np]);
        to = tnode_push(thief, to, t->level, t->index, steal_spec(thief, victim, m, t->spec));
        uint32_t slot = (path[np] * 2654435761u) >> 22;
        m->node[slot].from = path[np], m->node[slot].to = to;
    }
    return to;
}

/* Moves every second cell of victim's queue, in its order (a share of every priority: the top stays
 * with victim), or its only cell, into thief's.  Their specialisations are victim's: each is interned
 * again in thief's table (the root's when it is full), and their t-ancestry is copied into thief's
 * (steal_tnode).  Returns the number moved. */
size_t steal_from(worker *thief, worker *victim) {
    /* thief's room (its published size: only thief adds to its queue, others may only take from it) */
    size_t mine = atomic_load(&thief->queued);
    size_t room = thief->max_cells > mine ? thief->max_cells - mine : 0;
    if (room == 0) return 0;
    pthread_mutex_lock(&victim->mu);
    size_t n = victim->ncells, k = 0;
    cell *all = n > 0 ? malloc(n * sizeof *all) : NULL;
    cell *taken = all ? malloc(((n + 1) / 2) * sizeof *taken) : NULL;
    if (taken) {
        for (size_t i = 0; i < n; i++) pop_locked(victim, &all[i]);
        /* the kept ones go back into the buckets they left, whose chunks are spare now: no allocation */
        for (size_t i = 0; i < n; i++) {
            if (((i & 1) || n == 1) && k < room)
                taken[k++] = all[i];
            else
                push_locked(victim, &all[i]);
        }
        publish(victim);
    }
    pthread_mutex_unlock(&victim->mu);
    free(all);
    if (!taken) return 0;
    size_t moved = 0;
    /* their specialisations and t-ancestries, made again in thief's tables (victim's entries and nodes
     * never move, and these were made before victim queued the cells); small caches, as many cells
     * share them */
    steal_maps maps;
    memset(&maps, 0xff, sizeof maps);
    for (size_t i = 0; i < k && thief->specs; i++) {
        taken[i].spec = steal_spec(thief, victim, &maps, taken[i].spec);
        taken[i].col = steal_spec(thief, victim, &maps, taken[i].col);
        taken[i].tnode = steal_tnode(thief, victim, &maps, taken[i].tnode);
    }
    pthread_mutex_lock(&thief->mu);
    for (size_t i = 0; i < k; i++) {
        cell c = taken[i];
        if (push_locked(thief, &c))
            moved++;
        else
            thief->c.queue_dropped++;
    }
    publish(thief);
    pthread_mutex_unlock(&thief->mu);
    free(taken);
    if (k) {
        thief->c.steals++;
        thief->c.cells_stolen += moved;
    }
    return moved;
}
