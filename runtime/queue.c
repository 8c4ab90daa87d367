/*
 * A refiner's priority queue: a binary max-heap of cells on <f>.  With several refiners each has its
 * own, under its own lock (taken only when there are several), and a refiner whose queue runs dry, or
 * whose top lies far below another's, takes about half of that one's cells (steal_from).  Each queue
 * keeps at most max_queue / threads cells, so all of them together keep at most max_queue (with no
 * count shared between the refiners: a shared atomic written at every push costs more than the
 * cheapest cells' tests).
 */
#include "render_internal.h"

#include <stdlib.h>
#include <string.h>

static unsigned float_bits(float f) {
    unsigned u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* what the other refiners see of w's queue (its size and top); under w->mu */
static void publish(worker *w) {
    atomic_store_explicit(&w->queued, w->heap_n, memory_order_relaxed);
    atomic_store_explicit(&w->top_bits, w->heap_n ? float_bits(w->heap[0].var) : 0u, memory_order_relaxed);
}

/* the heap property below i, in place */
static void sift_down(cell *h, size_t n, size_t i) {
    cell x = h[i];
    while (1) {
        size_t l = 2 * i + 1;
        if (l >= n) break;
        size_t m = (l + 1 < n && h[l + 1].var > h[l].var) ? l + 1 : l;
        if (!(h[m].var > x.var)) break;
        h[i] = h[m];
        i = m;
    }
    h[i] = x;
}

/* Pushes into w's queue without the lock (the caller has it, or is alone); 0 when it is full. */
static int push_locked(worker *w, const cell *c) {
    if (w->heap_n >= w->max_cells) return 0;
    if (w->heap_n == w->heap_cap) {
        size_t cap = w->heap_cap ? w->heap_cap * 2 : 1024;
        if (cap > w->max_cells) cap = w->max_cells;
        cell *h = realloc(w->heap, cap * sizeof *h);
        if (!h) return 0;
        w->heap = h;
        w->heap_cap = cap;
    }
    size_t i = w->heap_n++;
    while (i > 0) {
        size_t p = (i - 1) / 2;
        if (!(w->heap[p].var < c->var)) break;
        w->heap[i] = w->heap[p];
        i = p;
    }
    w->heap[i] = *c;
    if (w->heap_n > w->peak_queue) w->peak_queue = w->heap_n;
    return 1;
}

PROFILED void heap_push(worker *w, const cell *c) {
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
        w->c.queue_dropped++; /* full: the cell stays as it was rendered, at its coarser level */
}

/* Takes the top cell of w's queue into *out; 0 when it is empty. */
PROFILED int heap_pop(worker *w, cell *out) {
    int many = w->r->nworkers > 1;
    if (many) pthread_mutex_lock(&w->mu);
    int got = w->heap_n > 0;
    if (got) {
        *out = w->heap[0];
        w->heap_n--;
        if (w->heap_n > 0) {
            w->heap[0] = w->heap[w->heap_n];
            sift_down(w->heap, w->heap_n, 0);
        }
    }
    if (many) {
        publish(w);
        pthread_mutex_unlock(&w->mu);
    }
    return got;
}

/* Moves the cells at odd positions of victim's heap (one of every two, from every depth of it: a
 * share of every priority), or its only cell, into thief's queue.  Their specialisations are
 * victim's: each is interned again in thief's table (the root's when it is full); their t-ancestry
 * starts again at the root.  Returns the number moved. */
size_t steal_from(worker *thief, worker *victim) {
    /* thief's room (its published size: only thief adds to its queue, others may only take from it) */
    size_t mine = atomic_load(&thief->queued);
    size_t room = thief->max_cells > mine ? thief->max_cells - mine : 0;
    if (room == 0) return 0;
    pthread_mutex_lock(&victim->mu);
    size_t n = victim->heap_n, k = 0;
    cell *taken = NULL;
    if (n > 0) taken = malloc((n + 1) / 2 * sizeof *taken);
    if (taken) {
        if (n == 1) {
            taken[k++] = victim->heap[0];
            victim->heap_n = 0;
        } else {
            size_t kept = 0;
            for (size_t i = 0; i < n; i++) {
                if ((i & 1) && k < room)
                    taken[k++] = victim->heap[i];
                else
                    victim->heap[kept++] = victim->heap[i];
            }
            victim->heap_n = kept;
            for (size_t i = kept / 2; i-- > 0;) sift_down(victim->heap, kept, i);
        }
        publish(victim);
    }
    pthread_mutex_unlock(&victim->mu);
    if (!taken) return 0;
    size_t moved = 0;
    /* their specialisations, made again in thief's table (victim's entries never move, and these were
     * made before victim queued the cells); a small cache, as many cells share one */
    struct {
        uint32_t from, to;
    } memo[256];
    memset(memo, 0xff, sizeof memo);
    for (size_t i = 0; i < k && thief->specs; i++) {
        uint32_t *ids[2] = {&taken[i].spec, &taken[i].col};
        for (int j = 0; j < 2; j++) {
            uint32_t id = *ids[j], slot = (id * 2654435761u) >> 24;
            if (id == 0 || id == PLAIN) continue;
            if (memo[slot].from != id) {
                memo[slot].from = id;
                memo[slot].to = isf_specs_intern(thief->specs, isf_specs_get(victim->specs, id)->choice);
            }
            *ids[j] = memo[slot].to;
        }
    }
    pthread_mutex_lock(&thief->mu);
    for (size_t i = 0; i < k; i++) {
        cell c = taken[i];
        c.tnode = 0; /* (the t-ancestry is victim's: marching behind c starts from its col) */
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
