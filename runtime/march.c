/*
 * Depth marching (section 2.3, fig. 3): behind a cell that cannot hold the surface, the first cell of
 * its column that may, found by walking the binary tree of t-splits.  A march is a state that asks
 * for one test at a time (march_next) and takes its result (march_take): march() runs one with
 * test_box, march_batch() runs several side by side, their tests batched (test_boxes).
 */
#include "render_internal.h"

#include <string.h>

/* One march behind c, at level L and index i, which cannot hold the surface: depth first along the
 * t-tree, testing the largest block that starts where the search stands and skipping the whole block
 * when it is empty.  At most MARCH_BUDGET tests: where the ranges of the blocks stay loose (a cell wide
 * in the image plane and thin in depth, whose affine form loses the product of the two extents, with
 * the surface barely outside it: a plane seen edge-on), a march could walk the whole depth in cells of
 * the first cell's thinness, 10^8 tests and more (docs/robustness.md, "Deep subdivision"). */
typedef struct {
    cell *c;
    uint32_t k, l; /* c's level; the level of the block under test */
    uint64_t end, j, jj, steps;
    /* the blocks that passed, per level, with their refined specialisations: a block inside one of them
     * is tested under it (else under c's column's) */
    uint64_t pass_index[MAX_LEVEL + 1];
    uint32_t pass_spec[MAX_LEVEL + 1];
    uint8_t pass_valid[MAX_LEVEL + 1];
    /* per level, the block that passed whose form excludes its back half in t (its test's halves,
     * box_test.empty): that half is not tested when the front one fails */
    uint64_t back_index[MAX_LEVEL + 1];
    uint8_t back_valid[MAX_LEVEL + 1];
    uint32_t col; /* holds behind c; the found cell's */
    uint32_t anc; /* where the search for the t-ancestor holding the next block starts (spec_behind_at) */
    int result;   /* -1 while marching; then 0, 1 or 2 (march's return value) */
} march_state;

static void march_begin(march_state *m, cell *c) {
    m->c = c;
    m->k = c->level;
    m->end = 1ull << m->k;
    m->j = c->index + 1;
    m->steps = 0;
    memset(m->pass_valid, 0, sizeof m->pass_valid);
    memset(m->back_valid, 0, sizeof m->back_valid);
    m->col = c->col;
    m->anc = c->tnode;
    m->result = -1;
    m->l = UINT32_MAX; /* (no block under test: the next starts at j) */
}

/* Block (l, jj) of m, and everything under it, excluded: the march goes on behind it. */
static void pass_over(march_state *m, uint32_t l, uint64_t jj) {
    m->j = (jj + 1) << (m->k - l);
    m->l = UINT32_MAX;
}

/* The next test of m: the block (l, jj) under *spec, as a cell in *t; 0 when m is finished (result). */
static int march_next(worker *w, march_state *m, cell *t) {
    cell *c = m->c;
    if (m->result >= 0) return 0;
    if (m->l == UINT32_MAX) {
        if (m->j >= m->end) {
            m->result = 0;
            return 0;
        }
        if (m->steps >= MARCH_BUDGET) {
            c->index = m->j;
            w->c.marches_cut++;
            m->result = 2;
            return 0;
        }
        block_from(m->k, m->j, &m->l, &m->jj);
        /* the back half of a block whose form excluded it: not tested, as if it had failed */
        while (m->l > 0 && (m->jj & 1) && m->back_valid[m->l - 1] && m->back_index[m->l - 1] == m->jj >> 1) {
            w->c.halves_excluded++;
            pass_over(m, m->l, m->jj);
            if (m->j >= m->end) {
                m->result = 0;
                return 0;
            }
            block_from(m->k, m->j, &m->l, &m->jj);
        }
    }
    uint32_t l = m->l;
    uint64_t jj = m->jj;
    /* behind c: its column's, or its deepest t-ancestor's that holds the block; refined inside each
     * block that passes */
    int anc_level;
    uint32_t spec = spec_behind_at(w, &m->anc, c->col, l, jj, &anc_level);
    for (uint32_t n = l; n-- > 0 && (int)n > anc_level;)
        if (m->pass_valid[n] && m->pass_index[n] == jj >> (l - n)) {
            spec = m->pass_spec[n];
            break;
        }
    w->c.march_steps++;
    m->steps++;
    *t = *c;
    t->level = l;
    t->index = jj;
    t->spec = spec;
    return 1;
}

/* The box of m's block t to test: a block above c's level is only entered, so its test computes the
 * halves in t its form excludes (no band, no split of its own); c's level's is the cell found, with
 * everything a cell's test finds. */
static void march_box(const worker *w, const march_state *m, const cell *t, box_test *b) {
    box_of_cell(w->r, t, b);
    if (t->level < m->k) b->axis = 0, b->t_halves = 1;
}

/* The result of the test march_next asked for (b, tested; t took it): hit, with t's <f> and refined
 * specialisation, and for a block above c's level the halves in t its form excludes (b->empty). */
static void march_take(worker *w, march_state *m, const box_test *b, const cell *t) {
    int hit = b->hit;
    cell *c = m->c;
    uint32_t l = m->l;
    uint64_t jj = m->jj;
    if (hit) {
        m->pass_valid[l] = 1, m->pass_index[l] = jj, m->pass_spec[l] = t->spec;
        if (jj + 1 == (1ull << l)) m->col = t->spec; /* a block that reaches t_far: its column's */
        if (l == m->k) {
            if (w->tchunks) {
                /* the blocks that passed on the way down, inside the deepest t-ancestor holding the cell
                 * found: their specialisations hold over c's image rectangle, so over every cell inside
                 * it behind which a later march or ray test goes */
                uint32_t h = tnode_holding(w, c->tnode, m->k, jj);
                int hl = h ? (int)tnode_at(w, h)->level : -1;
                for (uint32_t n = (uint32_t)(hl + 1); n < m->k; n++)
                    if (m->pass_valid[n] && m->pass_index[n] == jj >> (m->k - n) && m->pass_spec[n] != PLAIN)
                        h = tnode_push(w, h, n, m->pass_index[n], m->pass_spec[n]);
                c->tnode = h;
            }
            c->index = jj;
            c->var = t->var;
            c->spec = t->spec;
            c->band = t->band;
            c->empty = t->empty;
            c->axis = t->axis; /* (cell_took's for t, whose block c now is) */
            c->col = m->col;
            m->result = 1;
            return;
        }
        /* into the block: its front half first, unless the block's form excludes it (its test's
         * halves in t, march_box: docs/renderer.md, "Halves the parent excludes") */
        int empty = b->empty;
        if (empty == 3) { /* (neither half: as if it had failed) */
            w->c.halves_excluded += 2;
            pass_over(m, l, jj);
            return;
        }
        m->back_valid[l] = (empty & 2) != 0, m->back_index[l] = jj;
        m->l = l + 1;
        m->jj = jj << 1;
        if (empty & 1) { /* the front half: not tested, as if it had failed */
            w->c.halves_excluded++;
            m->jj |= 1;
        }
    } else {
        pass_over(m, l, jj);
    }
}

/* Returns 1 with c moved to the first cell behind it that may hold the surface, 2 when the march was
 * cut at c->index (everything in front excluded), 0 when nothing lies behind. */
PROFILED int march(worker *w, cell *c) {
    march_state m;
    march_begin(&m, c);
    cell t;
    while (march_next(w, &m, &t)) {
        box_test b;
        march_box(w, &m, &t, &b);
        test_box(w, &b);
        cell_took(&t, &b);
        march_take(w, &m, &b, &t);
    }
    return m.result;
}

/* march on each of n <= 2 BATCH_CELLS cells, side by side: every round tests the next block of each
 * unfinished march in one batch (test_boxes; batched kernels needed).  result[i] as march returns
 * for c[i]: the same tests and results as one march after the other (a march depends on its cell and
 * the t-ancestry, which marching does not change). */
PROFILED void march_batch(worker *w, cell *const *c, int n, int *result) {
    march_state m[2 * BATCH_CELLS];
    cell t[2 * BATCH_CELLS];
    box_test b[2 * BATCH_CELLS];
    int who[2 * BATCH_CELLS];
    for (int i = 0; i < n; i++) march_begin(&m[i], c[i]);
    while (1) {
        int nt = 0;
        for (int i = 0; i < n; i++)
            if (march_next(w, &m[i], &t[nt])) {
                march_box(w, &m[i], &t[nt], &b[nt]);
                who[nt++] = i;
            }
        if (!nt) break;
        test_boxes(w, b, nt);
        for (int q = 0; q < nt; q++) {
            cell_took(&t[q], &b[q]);
            march_take(w, &m[who[q]], &b[q], &t[q]);
        }
    }
    for (int i = 0; i < n; i++) result[i] = m[i].result;
}
