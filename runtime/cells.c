/*
 * Cells and their tests: the rAA kernel over a cell (under its specialisation), the t-ancestry that
 * marching tests under, the extents of eq. 9; and values along a ray (the value and point kernels),
 * with the root refinement of the ray caster and of leaves.
 */
#include "render_internal.h"
#include "raa_rules.h" /* (the queries of a test's range inlined: radius_in, bounds, affine_ok) */

#include <math.h>
#include <stdlib.h>
#include <string.h>



/* What a test under spec found, f: sets *var = <f>, counts, and with refined sets *refined to spec
 * refined by the decisions in w->decided (when decided) where f may hold 0, else spec; clears
 * w->decided.  Returns 1 when 0 may lie in f's range. */
static int take_result(worker *w, uint32_t spec, const isf_raa *f, int decided, float *var, uint32_t *refined) {
    w->c.raa_evals++;
    double a, b;
    bounds_lane(f, &a, &b); /* (isf_raa_radius and isf_raa_may_contain_zero, from one range) */
    *var = (float)radius_in(f, a, b);
    int hit = holds_zero(a, b);
    if (refined) *refined = spec;
    if (decided) {
        if (hit && refined)
            *refined = isf_specs_refine(w->specs, spec, w->decided); /* (clears w->decided) */
        else
            memset(w->decided, ISF_CHOICE_BOTH, isf_specs_nchoices(w->specs));
    }
    if (hit) return 1;
    w->c.cells_discarded++;
    return 0;
}

/* Whether the range f of a box that may hold the surface shows it as a thin sheet across the box
 * (docs/renderer.md, "Band leaves"): along the ray through a point (eu, ev) of its image rectangle, f's
 * affine form holds 0 only in the band of et where |m + t et| <= k (m = c + u eu + v ev), of depth
 * 2 k / |t| of the box's half-depth; that depth is at most BAND_DEPTH leaf depths along the central
 * ray, the band meets the box (|m| < |t| + k) at no fewer than BAND_INSIDE of its pixel centres (of an
 * 8 x 8 grid of points when it has more than 64), the box covers at most BAND_MAX_PIXELS pixels (an
 * iteration's work stays small), and it is not a leaf already.  wt: the box's half-depth along its
 * central ray (cell_extents', which its caller has). */
int band_of(const isf_renderer *r, const isf_raa *f, double wt, double ua, double ub, double va, double vb, double ta,
            double tb) {
    if (!r->band_leaves || !affine_ok(f) || (ub - ua) * (vb - va) > BAND_MAX_PIXELS) return 0;
    double t = fabs(f->t) * (1 - 8 * U), k = (f->k + 4 * U * (fabs(f->c) + fabs(f->u) + fabs(f->v))) * (1 + 8 * U);
    if (!(k < t)) return 0;
    double u0 = 0.5 * (ua + ub), v0 = 0.5 * (va + vb), t0 = 0.5 * (ta + tb);
    double foot = r->opt.leaf_depth * t0 * r->pu_len;
    if (ub - ua <= 1 && vb - va <= 1 && 2 * wt <= foot) return 0; /* a leaf (accept) */
    if (!(2 * k / t * wt <= BAND_DEPTH * foot)) return 0; /* the band's depth along the central ray */
    /* |m| < t + k: everywhere, nowhere, or at how many pixel centres */
    double in = t + k, mc = fabs(f->c), muv = fabs(f->u) + fabs(f->v);
    if (mc + muv < in) return 1;
    if (mc - muv >= in) return 0;
    /* the pixel centres themselves when there are at most 64, else an 8 x 8 grid */
    int i0, i1, j0, j1, ni = 8, nj = 8, inside = 0;
    pixel_span(ua, ub, r->cam.width, &i0, &i1);
    pixel_span(va, vb, r->cam.height, &j0, &j1);
    double ue = 0.5 * (ub - ua), ve = 0.5 * (vb - va), x0 = -7 / 8.0, y0 = -7 / 8.0, dx = 0.25, dy = 0.25;
    if ((i1 - i0) * (j1 - j0) <= 64) {
        ni = i1 - i0, nj = j1 - j0;
        x0 = (i0 + 0.5 - u0) / ue, y0 = (j0 + 0.5 - v0) / ve, dx = 1 / ue, dy = 1 / ve;
        if (ni <= 0 || nj <= 0) return 0;
    }
    for (int j = 0; j < nj; j++) {
        double m = f->c + f->v * (y0 + j * dy) + f->u * x0, du = f->u * dx;
        for (int i = 0; i < ni; i++, m += du) inside += fabs(m) < in;
    }
    return inside >= BAND_INSIDE * ni * nj;
}

/* The rAA kernel over the box: f, and the decisions it made (in w->decided) when it returns 1. */
static int eval_box(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb,
                    isf_raa *f) {
    isf_renderer *r = w->r;
    isf_raa xyz[3];
    isf_cell_coords(&r->cam, ua, ub, va, vb, ta, tb, xyz);
    if (spec == PLAIN) {
        if (r->raa) r->raa(xyz, r->params, f);
        else (void)r->plain_raa(xyz, r->params, isf_specs_get(r->plain_specs, 0), w->plain_decided, f);
        w->c.live_nodes += r->root_live;
        return 0;
    }
    w->c.live_nodes += isf_specs_live(w->specs, spec);
    return r->raa_spec(xyz, r->params, isf_specs_get(w->specs, spec), w->decided, f);
}

void raa_over(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb, isf_raa *f) {
    w->c.raa_evals++;
    if (eval_box(w, spec, ua, ub, va, vb, ta, tb, f)) memset(w->decided, ISF_CHOICE_BOTH, isf_specs_nchoices(w->specs));
}

/* The halves of the split along axis ('u', 'v', 't') of a box [ta, tb] in depth with range f that f's
 * affine form excludes (docs/renderer.md, "The refinement loop"): 1 the first (lower u, v or t), 2 the
 * second.  Over a half the form's symbol along the axis spans [-1, 0] or [0, 1], so its range there is
 * c -+ a / 2 +- (R - |a| / 2) with a the axis's coefficient and R = |u| + |v| + |t| + k; the half is
 * excluded when that range lies on one side of 0 (with the rounding of these sums).  The image-plane
 * halves meet at the box's centre exactly (floats whose mean is exact); the depth halves of a t-split
 * meet at the t-tree's boundary t_near + (2i + 1) h, which may lie a few ulps from the centre the
 * coordinates use, 0.5 (ta + tb): at most 8 U (|ta| + |tb|) away (t_near >= 0), i.e. 16 U (|ta| + |tb|) /
 * (tb - ta) of the symbol, over which the form moves by |a| times that: added to the radius (a ray's
 * interval is halved at 0.5 (ta + tb) itself, where it is only slack). */
static int halves_empty(const isf_raa *f, int axis, double ta, double tb) {
    if (!axis || !affine_ok(f)) return 0;
    double a = axis == 't' ? f->t : axis == 'u' ? f->u : f->v;
    double shift = axis == 't' ? fabs(a) * (16 * U * (fabs(ta) + fabs(tb)) / (tb - ta)) : 0.0; /* (NaN: none) */
    double rest = (fabs(f->u) + fabs(f->v) + fabs(f->t) - 0.5 * fabs(a) + f->k + shift) * (1 + 8 * U) +
                  8 * U * (fabs(f->c) + fabs(a));
    return (fabs(f->c - 0.5 * a) > rest ? 1 : 0) | (fabs(f->c + 0.5 * a) > rest ? 2 : 0);
}

/* A box's range kept for its band leaf: the box, the specialisation its cell took, its range. */
typedef struct band_form {
    double box[6];
    uint32_t spec;
    int next; /* the chain of its head (band_head), -1 at its end */
    isf_raa f;
} band_form;

static int band_head_of(double ua, double va, double ta) {
    uint64_t h = 0;
    double k[3] = {ua, va, ta};
    for (int i = 0; i < 3; i++) {
        uint64_t b;
        memcpy(&b, &k[i], sizeof b);
        h = (h ^ b) * 0x9E3779B97F4A7C15ull;
    }
    return (int)(h >> 58); /* (BAND_HEADS = 64) */
}
_Static_assert(BAND_HEADS == 64, "band_head_of takes 6 bits");

void bands_reset(worker *w) { w->nbands = 0; /* (the heads are cleared by the next band_keep) */ }

/* Keeps f, the range of box b whose test showed a band (when memory allows: else band_leaf evaluates it
 * again). */
static void band_keep(worker *w, const box_test *b, const isf_raa *f) {
    if (w->nbands == w->bands_cap) {
        int cap = w->bands_cap ? 2 * w->bands_cap : 64;
        band_form *g = realloc(w->bands, (size_t)cap * sizeof *g);
        if (!g) return;
        w->bands = g;
        w->bands_cap = cap;
    }
    if (!w->nbands) memset(w->band_head, 0xff, sizeof w->band_head);
    band_form *e = &w->bands[w->nbands];
    e->box[0] = b->ua, e->box[1] = b->ub, e->box[2] = b->va, e->box[3] = b->vb, e->box[4] = b->ta, e->box[5] = b->tb;
    e->spec = b->spec;
    e->f = *f;
    int h = band_head_of(b->ua, b->va, b->ta);
    e->next = w->band_head[h];
    w->band_head[h] = w->nbands++;
}

int band_kept(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb, isf_raa *f) {
    if (!w->nbands) return 0;
    for (int i = w->band_head[band_head_of(ua, va, ta)]; i >= 0; i = w->bands[i].next) {
        const band_form *e = &w->bands[i];
        if (e->spec == spec && e->box[0] == ua && e->box[1] == ub && e->box[2] == va && e->box[3] == vb &&
            e->box[4] == ta && e->box[5] == tb) {
            *f = e->f;
            return 1;
        }
    }
    return 0;
}

/* What a test of b found, f: b's hit, var and refined spec (take_result), and for a cell's box its band
 * (its range then kept for band_leaf) and the halves its form excludes (a ray's interval or a march's
 * block: the halves in t). */
static void take_box(worker *w, box_test *b, const isf_raa *f, int decided) {
    uint32_t spec = b->spec;
    b->hit = take_result(w, spec, f, decided, &b->var, &b->spec);
    b->band = b->axis && b->hit && band_of(w->r, f, b->wt, b->ua, b->ub, b->va, b->vb, b->ta, b->tb);
    b->empty = b->hit ? (uint8_t)halves_empty(f, b->axis ? b->axis : b->t_halves ? 't' : 0, b->ta, b->tb) : 0;
    if (b->band) band_keep(w, b, f);
}

/* Evaluates the rAA kernel over a cell under the specialisation spec (which must hold over it); returns
 * 1 when 0 may lie in the range; *var = <f>.  With refined, *refined = spec refined by what this test
 * decided when it returns 1 (it holds over this cell; a cell that is excluded needs none), else spec. */
PROFILED int test_cell(worker *w, uint32_t spec, double ua, double ub, double va, double vb, double ta, double tb,
                       float *var, uint32_t *refined) {
    isf_raa f;
    int decided = eval_box(w, spec, ua, ub, va, vb, ta, tb, &f);
    return take_result(w, spec, &f, decided, var, refined);
}

void test_box(worker *w, box_test *b) {
    isf_raa f;
    int decided = eval_box(w, b->spec, b->ua, b->ub, b->va, b->vb, b->ta, b->tb, &f);
    take_box(w, b, &f, decided);
}

/* c's box to test, under its spec, for its split (split_axis), and what the test found, back into c
 * (a cell that reaches t_far has its column's specialisation). */
void box_of_cell(const isf_renderer *r, const cell *c, box_test *b) {
    cell_t(r, c->level, c->index, &b->ta, &b->tb);
    b->ua = c->ua, b->ub = c->ub, b->va = c->va, b->vb = c->vb;
    b->spec = c->spec;
    double wu, wv, foot;
    cell_extents(r, c, &wu, &wv, &b->wt, &foot);
    b->axis = (uint8_t)split_axis_of(r, c, wu, wv, b->wt);
    b->t_halves = 0;
}
void cell_took(cell *c, const box_test *b) {
    c->axis = axis_code(b->axis);
    c->var = b->var;
    c->spec = b->spec;
    c->band = b->band;
    c->empty = b->empty;
    if (reaches_far(c)) c->col = c->spec;
}

/* Tests c under its spec (its parent's), which it refines. */
int test_child(worker *w, cell *c) {
    box_test b;
    box_of_cell(w->r, c, &b);
    test_box(w, &b);
    cell_took(c, &b);
    return b.hit;
}

/* test_cell of the m <= ISF_LANES boxes b[idx[0..m-1]], of one specialisation, in one call of a
 * batched kernel: raa_batch for unspecialised boxes, else raa_batch_spec. */
static void test_lanes(worker *w, box_test *b, const int *idx, int m) {
    isf_renderer *r = w->r;
    isf_raa_lanes xyz[3], out;
    double box[6][ISF_LANES];
    for (int l = 0; l < m; l++) {
        const box_test *bi = &b[idx[l]];
        box[0][l] = bi->ua, box[1][l] = bi->ub, box[2][l] = bi->va, box[3][l] = bi->vb, box[4][l] = bi->ta, box[5][l] = bi->tb;
    }
    isf_raa_cell_coords_n(m, &r->cam, (const double (*)[ISF_LANES])box, xyz);
    uint32_t spec = b[idx[0]].spec;
    int decided = 0;
    /* (lanes m and above are not read: the kernels' contract) */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
    if (spec == PLAIN) {
        r->raa_batch(m, xyz, r->params, &out);
    } else {
        /* every lane under the one specialisation: the kernel computes its live nodes only, so every
         * decision is of a choice live in each lane's own (none to drop, isf/kernel.h) */
        const isf_spec *sp = isf_specs_get(w->specs, spec);
        isf_spec_lanes sl;
        for (int l = 0; l < ISF_LANES; l++) sl.choice[l] = sp->choice;
        sl.live = sp->live;
        sl.segs = sp->segs, sl.nsegs = sp->nsegs, sl.out = sp->out;
        decided = r->raa_batch_spec(m, xyz, r->params, &sl, w->dec_lanes, &out);
    }
#pragma GCC diagnostic pop
    size_t nch = spec == PLAIN ? 0 : isf_specs_nchoices(w->specs);
    uint64_t live = spec == PLAIN ? r->root_live : isf_specs_live(w->specs, spec);
    /* the choices some lane decided: one look at each choice's ISF_LANES bytes (ISF_CHOICE_BOTH is 0) */
    uint32_t *which = w->dec_which, nw = 0;
    if (decided)
        for (size_t j = 0; j < nch; j++) {
            uint64_t q[ISF_LANES / 8];
            memcpy(q, w->dec_lanes + j * ISF_LANES, sizeof q);
            uint64_t o = 0;
            for (int k = 0; k < ISF_LANES / 8; k++) o |= q[k];
            if (o) which[nw++] = (uint32_t)j;
        }
    for (int l = 0; l < m; l++) {
        box_test *bi = &b[idx[l]];
        isf_raa f;
        isf_raa_lane_get(&out, l, &f);
        w->c.live_nodes += live;
        int any = 0;
        if (nw && isf_raa_may_contain_zero(&f)) /* this lane's decisions, as test_cell refines with them */
            for (uint32_t q = 0; q < nw; q++) {
                uint8_t d = w->dec_lanes[(size_t)which[q] * ISF_LANES + (size_t)l];
                w->decided[which[q]] = d;
                any |= d != ISF_CHOICE_BOTH;
            }
        take_box(w, bi, &f, any);
        /* (w->decided is all ISF_CHOICE_BOTH again: take_box refines with it, which clears it, or leaves
         * it untouched where no byte was set) */
    }
    for (uint32_t q = 0; q < nw; q++) memset(w->dec_lanes + (size_t)which[q] * ISF_LANES, ISF_CHOICE_BOTH, ISF_LANES);
}

/* test_cell of n <= 2 BATCH_CELLS boxes: the boxes of each specialisation, and the unspecialised ones,
 * ISF_LANES a call of a batched kernel.  Each box's hit, var and refined spec as test_cell gives them,
 * with the same counters.  A specialisation of at most SCALAR_GROUP boxes, and boxes without a batched
 * kernel for them (none, or none specialised), are tested one a call (the same results).
 * Boxes of different specialisations are not batched together, though the kernel allows it: the lanes
 * then compute the union of their live nodes, and on the peer models that cost more than it saved
 * (BENCHMARKS.md, "A specialisation per lane"). */
PROFILED void test_boxes(worker *w, box_test *b, int n) {
    int done[2 * BATCH_CELLS] = {0};
    for (int first = 0; first < n; first++) {
        if (done[first]) continue;
        uint32_t spec = b[first].spec;
        int idx[2 * BATCH_CELLS], m = 0;
        for (int i = first; i < n; i++) {
            if (done[i] || b[i].spec != spec) continue;
            idx[m++] = i;
            done[i] = 1;
        }
        int batched = spec == PLAIN ? w->r->raa_batch != NULL : w->r->raa_batch_spec != NULL && m > SCALAR_GROUP;
        if (!batched) {
            for (int l = 0; l < m; l++) test_box(w, &b[idx[l]]);
            continue;
        }
        for (int l = 0; l < m; l += ISF_LANES) test_lanes(w, b, idx + l, m - l < ISF_LANES ? m - l : ISF_LANES);
    }
}

/* test_child of n <= 2 BATCH_CELLS cells, their tests batched where the kernels allow (test_boxes);
 * hit[i] as test_child returns, with the same <f>, refined specialisations and counters. */
PROFILED void test_children(worker *w, cell *const *c, int n, int *hit) {
    box_test b[2 * BATCH_CELLS];
    for (int i = 0; i < n; i++) box_of_cell(w->r, c[i], &b[i]);
    test_boxes(w, b, n);
    for (int i = 0; i < n; i++) {
        hit[i] = b[i].hit;
        cell_took(c[i], &b[i]);
    }
}

/* The smallest t-block at or above level that holds the depths [t0, t1] (t0 <= t1): 1 with it in
 * *level_out, *index_out; 0 where t0 lies outside [t_near, t_far). */
int block_holding(const isf_renderer *r, uint32_t level, double t0, double t1, uint32_t *level_out,
                  uint64_t *index_out) {
    double h = r->t_h[level];
    double q = floor((t0 - r->t_near) / h);
    if (!(q >= 0 && q < (double)(1ull << level))) return 0; /* (level <= MAX_LEVEL: exact) */
    uint64_t index = (uint64_t)q;
    for (;;) {
        double a, b;
        cell_t(r, level, index, &a, &b);
        if (a <= t0 && t1 <= b) break;
        if (level == 0) return 0;
        level--, index >>= 1;
    }
    *level_out = level, *index_out = index;
    return 1;
}

/* The deepest ancestor at or above node n whose block holds the block (level, index). */
uint32_t tnode_holding(const worker *w, uint32_t n, uint32_t level, uint64_t index) {
    while (n != UINT32_MAX) {
        const tnode *t = tnode_at(w, n);
        if (t->level <= level && (index >> (level - t->level)) == t->index) return n;
        n = t->parent;
    }
    return 0;
}

/* Behind a cell whose t-ancestry is the chain from tnode and whose column's specialisation is col: the
 * specialisation that holds over the block (level, index), its deepest t-ancestor's that holds it, else
 * col; *held_level is that ancestor's level, -1 for col. */
uint32_t spec_behind_at(const worker *w, uint32_t *cursor, uint32_t col, uint32_t level, uint64_t index, int *held_level) {
    uint32_t anc = w->tchunks ? tnode_holding(w, *cursor, level, index) : 0;
    if (w->tchunks) *cursor = anc; /* (0: the root, which holds every block) */
    *held_level = anc ? (int)tnode_at(w, anc)->level : -1;
    return anc ? tnode_at(w, anc)->spec : col;
}
uint32_t spec_behind(const worker *w, uint32_t tnode, uint32_t col, uint32_t level, uint64_t index, int *held_level) {
    return spec_behind_at(w, &tnode, col, level, index, held_level);
}

/* A new node under parent for the t-block (level, index) with a specialisation that holds over it and
 * over the image rectangle of every cell that will carry the node; parent when the ancestry is full. */
uint32_t tnode_push(worker *w, uint32_t parent, uint32_t level, uint64_t index, uint32_t spec) {
    if (w->ntnodes >= w->max_tnodes) return parent;
    size_t ch = w->ntnodes >> TNODE_CHUNK_BITS;
    if (ch == w->ntchunks) {
        if (!(w->tchunks[ch] = malloc(TNODE_CHUNK * sizeof(tnode)))) return parent;
        w->ntchunks++;
    }
    tnode *t = &w->tchunks[ch][w->ntnodes & (TNODE_CHUNK - 1)];
    t->index = index;
    t->level = level;
    t->spec = spec;
    t->parent = parent;
    return (uint32_t)w->ntnodes++;
}

/* A node for the t-split of c (its children's); c's own when the ancestry is full. */
uint32_t tnode_split(worker *w, const cell *c) {
    if (!w->tchunks || c->spec == PLAIN) return c->tnode;
    return tnode_push(w, c->tnode, c->level, c->index, c->spec);
}


/* ---------------------------------------------------------------------------------------------- */
/* values along a ray                                                                             */


/* The specialisation to evaluate at a point under, or NULL for the plain kernels.  Where spec holds the
 * specialised point and value kernels give the plain ones' doubles, bit for bit.  A large graph's
 * specialised kernels loop over the segments spec lists, a jump each (isf/kernel.h,
 * ISF_SPEC_LOOP_NODES), against the plain kernels' straight-line code compiled by the optimising
 * backend: from about a tenth of the segments on, the plain kernels are the faster (the colonnade's
 * point kernel: a leaf's 20 segments 0.38 us, all 823 nodes 0.84 us; BENCHMARKS.md, "Pruning"). */
static const isf_spec *point_spec(const worker *w, uint32_t spec) {
    if (spec == PLAIN) return NULL;
    const isf_spec *sp = isf_specs_get(w->specs, spec);
    return sp->nsegs < w->r->many_segs ? sp : NULL;
}

/* The point kernel at x under the specialisation spec (which must hold at x). */
void point_at(worker *w, uint32_t spec, const double x[3], double out[4]) {
    isf_renderer *r = w->r;
    w->c.point_evals++;
    const isf_spec *sp = point_spec(w, spec);
    if (!sp)
        r->point(x, r->params, out);
    else
        r->point_spec(x, r->params, sp, out);
}

/* f at o + t d, by the value kernel (or the point kernel's value), under spec. */
PROFILED double value_at(worker *w, uint32_t spec, const double d[3], double t) {
    isf_renderer *r = w->r;
    double x[3] = {r->cam.o[0] + t * d[0], r->cam.o[1] + t * d[1], r->cam.o[2] + t * d[2]};
    const isf_spec *sp = point_spec(w, spec);
    if (sp) {
        w->c.value_evals++;
        return r->value_spec(x, r->params, sp);
    }
    if (r->value) {
        w->c.value_evals++;
        return r->value(x, r->params);
    }
    double out[4];
    point_at(w, spec, x, out);
    return out[0];
}

/* The batched kernels' lanes: coordinate k of lane i at p[k * ISF_POINT_LANES + i]; lanes n and above
 * repeat lane 0 (every lane is computed). */
static void soa_points(int n, const double (*x)[3], double p[3 * ISF_POINT_LANES]) {
    for (int i = 0; i < ISF_POINT_LANES; i++)
        for (int k = 0; k < 3; k++) p[k * ISF_POINT_LANES + i] = x[i < n ? i : 0][k];
}

void points_at(worker *w, uint32_t spec, int n, const double (*x)[3], double (*out)[4]) {
    isf_renderer *r = w->r;
    const isf_spec *sp = point_spec(w, spec);
    if (n <= 1 || !r->point_batch || (sp && !r->point_batch_spec)) {
        for (int i = 0; i < n; i++) point_at(w, spec, x[i], out[i]);
        return;
    }
    double p[3 * ISF_POINT_LANES], o[4 * ISF_POINT_LANES];
    soa_points(n, x, p);
    if (sp) r->point_batch_spec(p, r->params, sp, o);
    else r->point_batch(p, r->params, o);
    w->c.point_evals += (uint64_t)n;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 4; k++) out[i][k] = o[k * ISF_POINT_LANES + i];
}

void values_at(worker *w, uint32_t spec, int n, const double (*d)[3], const double *t, double *f) {
    isf_renderer *r = w->r;
    const isf_spec *sp = point_spec(w, spec);
    if (n <= 1 || !r->value || !r->value_batch || (sp && !r->value_batch_spec)) {
        for (int i = 0; i < n; i++) f[i] = value_at(w, spec, d[i], t[i]);
        return;
    }
    double x[ISF_POINT_LANES][3], p[3 * ISF_POINT_LANES], o[ISF_POINT_LANES];
    for (int i = 0; i < n; i++) /* (as value_at makes it) */
        for (int k = 0; k < 3; k++) x[i][k] = r->cam.o[k] + t[i] * d[i][k];
    soa_points(n, (const double (*)[3])x, p);
    if (sp) r->value_batch_spec(p, r->params, sp, o);
    else r->value_batch(p, r->params, o);
    w->c.value_evals += (uint64_t)n;
    for (int i = 0; i < n; i++) f[i] = o[i];
}

/* A root of f along o + t d in [a, b], where fa = f(a) and fb = f(b) have opposite signs: the Illinois
 * variant of regula falsi (bisection where the secant leaves the bracket), until the bracket is at
 * most tol long or after maxit evaluations. */
PROFILED double refine_root(worker *w, uint32_t spec, const double d[3], double a, double b, double fa, double fb,
                            double tol, int maxit) {
    double root;
    refine_roots(w, spec, 1, (const double (*)[3])d, &a, &b, &fa, &fb, &tol, maxit, &root);
    return root;
}

/* refine_root of each of n rays, side by side: every round evaluates the next point of each unfinished one
 * in one batch (values_at: one ray is evaluated as value_at does). */
void refine_roots(worker *w, uint32_t spec, int n, const double (*d)[3], const double *a0, const double *b0,
                  const double *fa0, const double *fb0, const double *tol, int maxit, double *root) {
    double a[ISF_POINT_LANES], b[ISF_POINT_LANES], fa[ISF_POINT_LANES], fb[ISF_POINT_LANES], c[ISF_POINT_LANES];
    int side[ISF_POINT_LANES], done[ISF_POINT_LANES];
    for (int i = 0; i < n; i++) a[i] = a0[i], b[i] = b0[i], fa[i] = fa0[i], fb[i] = fb0[i], side[i] = 0, done[i] = 0;
    for (int it = 0; it < maxit; it++) {
        double dd[ISF_POINT_LANES][3], tt[ISF_POINT_LANES], fc[ISF_POINT_LANES];
        int who[ISF_POINT_LANES], m = 0;
        for (int i = 0; i < n; i++) {
            if (done[i] || !(b[i] - a[i] > tol[i])) {
                done[i] = done[i] ? done[i] : 1;
                continue;
            }
            c[i] = (a[i] * fb[i] - b[i] * fa[i]) / (fb[i] - fa[i]);
            if (!(c[i] > a[i] && c[i] < b[i])) c[i] = 0.5 * (a[i] + b[i]);
            if (!(c[i] > a[i] && c[i] < b[i])) { /* the bracket is down to adjacent doubles */
                done[i] = 1;
                continue;
            }
            for (int k = 0; k < 3; k++) dd[m][k] = d[i][k];
            tt[m] = c[i];
            who[m++] = i;
        }
        if (!m) break;
        values_at(w, spec, m, (const double (*)[3])dd, tt, fc);
        for (int q = 0; q < m; q++) {
            int i = who[q];
            if (fc[q] == 0 || isnan(fc[q])) {
                done[i] = 2; /* the root is c */
            } else if ((fc[q] < 0) == (fb[i] < 0)) {
                b[i] = c[i], fb[i] = fc[q];
                if (side[i] == -1) fa[i] *= 0.5;
                side[i] = -1;
            } else {
                a[i] = c[i], fa[i] = fc[q];
                if (side[i] == 1) fb[i] *= 0.5;
                side[i] = 1;
            }
        }
    }
    for (int i = 0; i < n; i++) root[i] = done[i] == 2 ? c[i] : fabs(fa[i]) < fabs(fb[i]) ? a[i] : b[i];
}
