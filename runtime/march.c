/*
 * Depth marching (section 2.3, fig. 3): behind a cell that cannot hold the surface, the first cell of
 * its column that may, found by walking the binary tree of t-splits.
 */
#include "render_internal.h"

#include <string.h>

/* c, at level L and index i, cannot hold the surface.  Finds the first cell behind it, at the same
 * level and with the same image-plane extent, that may: depth first along the t-tree, testing the
 * largest block that starts where the search stands and skipping the whole block when it is empty.
 * At most MARCH_BUDGET tests: where the ranges of the blocks stay loose (a cell wide in the image
 * plane and thin in depth, whose affine form loses the product of the two extents, with the surface
 * barely outside it: a plane seen edge-on), a march could walk the whole depth in cells of the first
 * cell's thinness, 10^8 tests and more (docs/robustness.md, "Deep subdivision").  Then it stops at
 * index j, the first cell not yet excluded, and returns 2 with c->index = j. Returns 1 with c updated, or 0 when nothing lies behind. */
PROFILED int march(worker *w, cell *c) {
    isf_renderer *r = w->r;
    uint32_t k = c->level;
    uint64_t end = 1ull << k;
    uint64_t j = c->index + 1;
    uint64_t steps = 0;
    /* the blocks that passed, per level, with their refined specialisations: a block inside one of them
     * is tested under it (else under c's column's) */
    uint64_t pass_index[MAX_LEVEL + 1];
    uint32_t pass_spec[MAX_LEVEL + 1];
    uint8_t pass_valid[MAX_LEVEL + 1];
    memset(pass_valid, 0, sizeof pass_valid);
    uint32_t col = c->col; /* holds behind c; the found cell's */
    while (j < end) {
        if (steps >= MARCH_BUDGET) {
            c->index = j;
            w->c.marches_cut++;
            return 2;
        }
        uint32_t l = k;
        uint64_t jj = j;
        while (l > 0 && (jj & 1) == 0) {
            jj >>= 1;
            l--;
        }
        while (1) {
            double ta, tb;
            cell_t(r, l, jj, &ta, &tb);
            float var;
            /* behind c: its column's, or its deepest t-ancestor's that holds the block; refined inside
             * each block that passes */
            uint32_t spec = c->col;
            uint32_t anc = w->tnodes ? tnode_holding(w, c->tnode, l, jj) : 0;
            int anc_level = anc ? (int)w->tnodes[anc].level : -1;
            if (anc) spec = w->tnodes[anc].spec;
            for (uint32_t m = l; m-- > 0 && (int)m > anc_level;)
                if (pass_valid[m] && pass_index[m] == jj >> (l - m)) {
                    spec = pass_spec[m];
                    break;
                }
            w->c.march_steps++;
            steps++;
            if (test_cell(w, spec, c->ua, c->ub, c->va, c->vb, ta, tb, &var, &spec)) {
                pass_valid[l] = 1, pass_index[l] = jj, pass_spec[l] = spec;
                if (jj + 1 == (1ull << l)) col = spec; /* a block that reaches t_far: its column's */
                if (l == k) {
                    if (w->tnodes) c->tnode = tnode_holding(w, c->tnode, k, jj);
                    c->index = jj;
                    c->var = var;
                    c->spec = spec;
                    c->col = col;
                    return 1;
                }
                l++;
                jj <<= 1;
            } else {
                j = (jj + 1) << (k - l);
                break;
            }
        }
    }
    return 0;
}
