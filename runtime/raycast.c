/*
 * The ray caster, the baseline: per pixel the first root along the ray through its centre, isolated
 * with the rAA kernel and refined with the value kernel.  The progressive renderer's leaves, the
 * reference (reference.c) and picking use the same search.
 */
#include "render_internal.h"

#include <math.h>

/* The first root along the ray through the image point (u, v): o + t d, t in [t_start, t_far].
 * Intervals are taken front to back; one that the rAA kernel excludes holds no root, the others are
 * halved.  The ray caster (and a leaf) accepts the first interval that is at most ray_tolerance (1/16)
 * pixel footprints long.  The reference only accepts one whose ends have opposite signs once it is at
 * most 2^-16 footprints long, and halves the others on, down to 2^-40 of the depth (then a tangent:
 * the ranges cannot tell the surface from the ray): an early exit can miss neither a thin feature nor
 * a root in front of another.  A sign change is then refined with the value kernel to near machine
 * precision.
 *
 * A search is a state that asks for one interval test at a time (root_next) and takes its result
 * (root_take): first_root runs one with test_box, first_roots runs several side by side, their tests
 * batched (test_boxes), for the ray caster's and the reference's rays. */
void root_begin(root_search *s, const isf_renderer *r, uint32_t spec, double u, double v, int mode, const double d[3],
                double t_start) {
    s->stack[0].a = t_start;
    s->stack[0].b = r->t_far;
    s->stack[0].spec = spec;
    s->sp = 1;
    s->u = u, s->v = v;
    for (int i = 0; i < 3; i++) s->d[i] = d[i];
    s->tol_px = mode == ROOT_RAY ? r->opt.ray_tolerance : mode == ROOT_LEAF ? 1.0 / 16 : 0x1p-16;
    s->exact = mode == ROOT_EXACT;
    s->result = -1;
    s->next = s->end = 0; /* (not a leaf's search) */
    s->touch = 0;
    s->lk = 0, s->col = spec, s->tnode = 0;
}

/* The search from t_start (in c) on along the ray through (u, v), in c's pixel: first the rest of c,
 * under c's specialisation, then block by block behind it, as a march goes (march.c): at each step
 * the largest block of the t-tree that starts there, at most c's size, under the specialisation of
 * c's deepest t-ancestor that holds it (which may be a block that an earlier march passed), else c's
 * column's.  The first root lies near the leaf far more often than not, and the blocks there are
 * tested under specialisations that prune more than the column's. */
void root_begin_leaf(root_search *s, const isf_renderer *r, const cell *c, double u, double v, const double d[3],
                     double t_start) {
    double ta, tb;
    cell_t(r, c->level, c->index, &ta, &tb);
    root_begin(s, r, c->spec, u, v, ROOT_LEAF, d, t_start);
    s->stack[0].b = tb;
    if (!(t_start < tb)) s->sp = 0; /* (nothing of c left: the blocks behind it alone) */
    s->lk = c->level;
    s->next = c->index + 1;
    s->end = 1ull << c->level;
    s->col = c->col;
    s->tnode = c->tnode;
}

/* The next interval of s to test, into *b; 0 when s is finished (s->result). */
static int root_next(const worker *w, root_search *s, box_test *b) {
    if (s->result >= 0) return 0;
    if (s->touch == 1) { /* (a leaf's valley first: progressive.c, touch_at) */
        s->touch = 2;
        b->ua = b->ub = s->u;
        b->va = b->vb = s->v;
        b->ta = s->touch_a, b->tb = s->touch_b;
        b->spec = s->touch_spec;
        b->axis = 0;
        b->t_halves = 0;
        return 1;
    }
    if (s->sp == 0 && s->next < s->end) { /* a leaf's search: the next block behind it */
        uint32_t l;
        uint64_t jj;
        int held_level;
        block_from(s->lk, s->next, &l, &jj);
        cell_t(w->r, l, jj, &s->stack[0].a, &s->stack[0].b);
        s->stack[0].spec = spec_behind_at(w, &s->tnode, s->col, l, jj, &held_level); /* (s->tnode: the cursor) */
        s->sp = 1;
        s->next = (jj + 1) << (s->lk - l);
    }
    if (s->sp == 0) {
        s->result = 0;
        return 0;
    }
    s->sp--;
    b->ua = b->ub = s->u;
    b->va = b->vb = s->v;
    b->ta = s->stack[s->sp].a;
    b->tb = s->stack[s->sp].b;
    b->spec = s->stack[s->sp].spec;
    b->axis = 0; /* (a ray's interval: no band; the halves in t) */
    b->t_halves = 1;
    return 1;
}

/* The result of the test root_next asked for (b, tested: hit, var, and spec refined). */
static void root_take(worker *w, root_search *s, const box_test *b) {
    if (s->touch == 2) { /* the valley's interval: the root there when it passes, else the search as before */
        s->touch = 0;
        if (b->hit) {
            s->t = s->touch_t;
            s->var = b->var;
            s->result = 1;
        }
        return;
    }
    if (!b->hit) return;
    isf_renderer *r = w->r;
    double ta = b->ta, tb = b->tb;
    uint32_t held = b->spec; /* the interval's, refined by its test */
    double tol = s->tol_px * tb * r->pu_len;
    double mid = 0.5 * (ta + tb);
    int last = !(mid > ta && mid < tb) || s->sp + 2 > (int)(sizeof s->stack / sizeof s->stack[0]) ||
               (s->exact && tb - ta <= 0x1p-40 * tb);
    if (tb - ta <= tol || last) {
        double fa = value_at(w, held, s->d, ta), fb = value_at(w, held, s->d, tb);
        int change = (fa < 0) != (fb < 0) && !isnan(fa) && !isnan(fb);
        if (!change && s->end && !last && !isnan(fb)) {
            /* A leaf's search: an interval that passes without a sign change most often lies just in
             * front of the surface (its range is conservative; and a block of the search ends at the
             * leaf's back, where the surface tends to lie just behind).  A sign change within one more
             * interval's length behind it is taken for the root, under the column's specialisation,
             * which holds there: the depth is then the root's (within that length where the interval
             * held a grazing root), not the interval's middle. */
            double tc = tb + (tb - ta), fc = tc <= r->t_far ? value_at(w, s->col, s->d, tc) : NAN;
            if (!isnan(fc) && (fb < 0) != (fc < 0)) {
                s->t = refine_root(w, s->col, s->d, tb, tc, fb, fc, 0x1p-50 * tc, 200);
                s->var = b->var;
                s->result = 1;
                return;
            }
        }
        if (change || !s->exact || last) {
            s->t = change ? refine_root(w, held, s->d, ta, tb, fa, fb, 0x1p-50 * tb, 200) : mid;
            s->var = b->var;
            s->result = 1;
            return;
        }
    }
    /* the halves, front first, but for those the interval's form excludes (its range over each:
     * halves_empty; mid is the coordinates' centre, the same double) */
    if (b->empty) w->c.halves_excluded += (b->empty & 1) + (b->empty >> 1);
    if (!(b->empty & 2)) {
        s->stack[s->sp].a = mid;
        s->stack[s->sp].b = tb;
        s->stack[s->sp].spec = held;
        s->sp++;
    }
    if (!(b->empty & 1)) {
        s->stack[s->sp].a = ta;
        s->stack[s->sp].b = mid;
        s->stack[s->sp].spec = held;
        s->sp++;
    }
}

/* Runs the search s (begun) to its end, a test at a time. */
void first_roots_one(worker *w, root_search *s) {
    box_test b;
    while (root_next(w, s, &b)) {
        test_box(w, &b); /* (a ray's interval: axis 0, no band; its halves in t) */
        root_take(w, s, &b);
    }
}

/* Returns 1 on a hit, with t and the variance of the interval. */
int first_root(worker *w, uint32_t spec, double u, double v, int mode, const double d[3], double t_start,
               double *t_hit, float *var_hit) {
    root_search s;
    root_begin(&s, w->r, spec, u, v, mode, d, t_start);
    first_roots_one(w, &s);
    if (s.result == 1) *t_hit = s.t, *var_hit = s.var;
    return s.result == 1;
}

/* n <= RAY_BATCH searches side by side (begun): every round tests the next interval of each unfinished
 * one together (test_boxes: in batches where the kernels allow it).  Each ends as first_root would: the same tests
 * and results, since a search depends on its ray alone. */
void first_roots(worker *w, root_search *const *s, int n) {
    box_test b[RAY_BATCH];
    int who[RAY_BATCH];
    while (1) {
        int nb = 0;
        for (int i = 0; i < n; i++)
            if (root_next(w, s[i], &b[nb])) who[nb++] = i;
        if (!nb) break;
        test_boxes(w, b, nb);
        for (int q = 0; q < nb; q++) root_take(w, s[who[q]], &b[q]);
    }
}

/* Pixel p's record from its centre ray's search s (finished). */
static void ray_record(worker *w, uint64_t p, const root_search *s) {
    isf_renderer *r = w->r;
    uint32_t rec = 0;
    if (s->result == 1) {
        double t = s->t;
        double x[3] = {r->cam.o[0] + t * s->d[0], r->cam.o[1] + t * s->d[1], r->cam.o[2] + t * s->d[2]};
        double out[4];
        point_at(w, PLAIN, x, out);
        rec = shade_point(w, x, out + 1, s->var);
        if (rec) rec_at(r, rec)->depth = (float)(t * norm3(s->d));
    }
    r->pix[p] = rec;
}

/* The rays through the centres of pixels p to p + n - 1 (n <= RAY_BATCH), their searches side by side
 * (first_roots); the reference with samples > 1 also averages the
 * colour of k x k rays over each pixel (reference.c). */
void cast_rays(worker *w, uint64_t p, int n) {
    isf_renderer *r = w->r;
    int exact = r->opt.method == ISF_METHOD_REFERENCE;
    root_search s[RAY_BATCH], *sp[RAY_BATCH] = {0};
    for (int q = 0; q < n; q++) {
        uint64_t pq = p + (uint64_t)q;
        sp[q] = &s[q];
        double u = (double)(pq % r->cam.width) + 0.5, v = (double)(pq / r->cam.width) + 0.5, d[3];
        ray_dir(r, u, v, d);
        root_begin(&s[q], r, r->root_spec, u, v, exact ? ROOT_EXACT : ROOT_RAY, d, r->t_near);
    }
    first_roots(w, sp, n);
    for (int q = 0; q < n; q++) {
        uint64_t pq = p + (uint64_t)q;
        ray_record(w, pq, &s[q]);
        if (r->ss_rgb) reference_samples(w, (int)(pq % r->cam.width), (int)(pq / r->cam.width));
    }
}

int isf_renderer_pick(isf_renderer *r, double u, double v, double *distance, double point[3]) {
    if (!r) return 0;
    pthread_mutex_lock(&r->mu);
    int hit = 0;
    if (!r->empty && isfinite(u) && isfinite(v)) {
        double d[3], t;
        float var;
        ray_dir(r, u, v, d);
        hit = first_root(&r->w[0], r->root_spec, u, v, ROOT_EXACT, d, r->t_near, &t, &var);
        if (hit) {
            if (distance) *distance = t * norm3(d);
            if (point)
                for (int k = 0; k < 3; k++) point[k] = r->cam.o[k] + t * d[k];
        }
    }
    pthread_mutex_unlock(&r->mu);
    return hit;
}
