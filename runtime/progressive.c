/*
 * The progressive loop (sections 2.2 to 2.5): an iteration takes the cell of largest <f> from the
 * queue, splits it along u, v or t (eq. 9) and processes its children: one that may hold the surface
 * is rendered (shaded at its centre, eq. 11, or where its pixel's ray meets the surface) and queued
 * unless it is a leaf; one that cannot is marched behind (march.c).
 */
#include "render_internal.h"

#include <math.h>
#include <string.h>

/* Renders a cell into a record that its pixels then show: shaded at its centre (eq. 11); a leaf (with
 * refine_leaves) where the ray through the one pixel centre it covers meets the surface. */
/* Shades the point x (the point kernel's gradient, under spec, which holds at x) and shows it in the
 * pixels of c. */
static void shade_cell_at(worker *w, const cell *c, uint32_t spec, const double x[3], double variance) {
    double out[4];
    point_at(w, spec, x, out);
    fill_pixels(w->r, c->ua, c->ub, c->va, c->vb, shade_point(w, x, out + 1, variance));
}

/* A leaf's pixel from its search from the leaf on (finished): shaded at the first root, under the
 * leaf's specialisation where the root lies in it, else the column's; or the background. */
static void leaf_found(worker *w, const leaf_search *ls) {
    isf_renderer *r = w->r;
    const cell *c = &ls->c;
    if (ls->s.result != 1) {
        fill_pixels(r, c->ua, c->ub, c->va, c->vb, 0);
        return;
    }
    double ta, tb, t0 = ls->s.t, x[3];
    cell_t(r, c->level, c->index, &ta, &tb);
    for (int i = 0; i < 3; i++) x[i] = r->cam.o[i] + t0 * ls->s.d[i];
    shade_cell_at(w, c, t0 >= ta && t0 <= tb ? c->spec : c->col, x, c->var);
}

/* The most refined specialisation known to hold over the depths [t0, t1] of c's column (t0 >= c's front):
 * c's own inside it, else the deepest t-ancestor's whose block holds them (as a leaf's search takes it),
 * else the column's. */
static uint32_t spec_over(const worker *w, const cell *c, double ta, double tb, double t0, double t1) {
    if (t0 >= ta && t1 <= tb) return c->spec;
    uint32_t level;
    uint64_t index;
    if (!block_holding(w->r, c->level, t0, t1, &level, &index)) return c->col;
    int held;
    return spec_behind(w, c->tnode, c->col, level, index, &held);
}

/* A leaf c whose probes along its pixel's ray (pt, pf: n of them, increasing, one sign all along) show no
 * sign change: where f comes nearest 0.  The probe of least |f| and its neighbours bracket f's valley
 * (a ridge where f < 0); the secants through the two probes on each side of it meet at ts (exactly where
 * f is a V of two linear pieces, as at a sheet that f meets without crossing it: CSG of coincident
 * faces makes them).  m is the probe of least |f| (the first such).  Returns 1 with *ts and *fs = f(ts)
 * when ts lies in the bracket, else 0. */
static int valley_of(worker *w, const cell *c, const double d[3], double ta, double tb, const double *pt,
                     const double *pf, int n, int m, double *ts, double *fs) {
    /* the valley right of m (secants m-1..m and m+1..m+2), or left of it (m-2..m-1 and m..m+1) */
    for (int side = 0; side < 2; side++) {
        int l0 = side ? m - 2 : m - 1, r0 = side ? m : m + 1;
        if (l0 < 0 || r0 + 1 >= n) continue;
        double sl = (pf[l0 + 1] - pf[l0]) / (pt[l0 + 1] - pt[l0]), sr = (pf[r0 + 1] - pf[r0]) / (pt[r0 + 1] - pt[r0]);
        double sg = pf[m] < 0 ? -1.0 : 1.0;
        if (!(sg * sl < 0 && sg * sr > 0)) continue;
        double t = (pf[r0] - pf[l0] + sl * pt[l0] - sr * pt[r0]) / (sl - sr);
        if (!(t > pt[l0 + 1] && t < pt[r0])) continue;
        *ts = t;
        *fs = value_at(w, spec_over(w, c, ta, tb, t, t), d, t);
        return !isnan(*fs);
    }
    return 0;
}

/* The searches of the leaves waiting in w->pend, side by side, and their pixels. */
static void finish_leaves(worker *w) {
    int n = w->npend;
    if (!n) return;
    root_search *s[LEAF_PENDING] = {0};
    for (int q = 0; q < n; q++) s[q] = &w->pend[q].s;
    first_roots(w, s, n);
    w->npend = 0;
    for (int q = 0; q < n; q++) leaf_found(w, &w->pend[q]);
}

/* The pixel of c at (u0, v0) (ray direction d), everything in front of ta excluded: decided by the ray
 * caster's test from ta on, under c's column's specialisation; shaded at the first root, or
 * background.  In a batch (w->defer) the search waits for its end and runs beside the others
 * (finish_leaves).  With touch_t > 0 the search first tests [touch_t - touch_h, touch_t + touch_h] under
 * touch_spec (valley_or_search). */
static void search_behind_touch(worker *w, const cell *c, double u0, double v0, const double d[3], double ta,
                                double touch_t, double touch_h, uint32_t touch_spec) {
    leaf_search one, *ls = &one;
    if (w->defer) {
        if (w->npend == LEAF_PENDING) finish_leaves(w);
        ls = &w->pend[w->npend++];
    }
    ls->c = *c;
    root_begin_leaf(&ls->s, w->r, c, u0, v0, d, ta);
    if (touch_t > 0) {
        ls->s.touch = 1, ls->s.touch_a = touch_t - touch_h, ls->s.touch_b = touch_t + touch_h, ls->s.touch_t = touch_t;
        ls->s.touch_spec = touch_spec;
    }
    if (ls == &one) {
        first_roots_one(w, &one.s);
        leaf_found(w, &one);
    }
}
static void search_behind(worker *w, const cell *c, double u0, double v0, const double d[3], double ta) {
    search_behind_touch(w, c, u0, v0, d, ta, 0.0, 0.0, 0);
}

static int valley_or_search(worker *w, const cell *c, double u0, double v0, const double d[3], double ta, double tb,
                            double t_start, double len, double *pt, double *pf, double *t);

/* The probes of a leaf's ray (direction d) from t_start on: f at t_start and 1, 2, 4 and 8 leaf depths
 * (len) behind, each under the most refined specialisation that holds there (spec_over), into pt, pf,
 * up to the first NaN (not stored) or the first sign change (stored).  Returns how many it stored. */
static int leaf_probes(worker *w, const cell *c, double ta, double tb, const double d[3], double t_start, double len,
                       double pt[5], double pf[5]) {
    int n = 0;
    for (int q = 0; q < 5; q++) {
        double t = t_start + len * (q ? (double)(1 << (q - 1)) : 0.0);
        double f = value_at(w, spec_over(w, c, ta, tb, t, t), d, t);
        if (isnan(f)) break;
        pt[n] = t, pf[n++] = f;
        if ((f < 0) != (pf[0] < 0)) break;
    }
    return n;
}

/* A band leaf (docs/renderer.md, "Band leaves"): c passed its test with a range f = c + u eu + v ev +
 * t et + k ek that shows a thin sheet across it (band_of).  Along the ray through a pixel centre at
 * (eu, ev), f's affine form holds 0 only for et in the band [(-m - k) / t, (-m + k) / t] (m = c + u eu
 * + v ev), and everything in front of c was excluded: so in c the pixel's first root lies in the
 * band, and none lies in front of the band's front a (or of c's front, or of its back where the band
 * lies behind c).  From a to the band's end (at most BAND_DEPTH + 1 leaf depths; behind c under its
 * column's specialisation) the value kernel looks for the first sign change a leaf depth a step, as
 * a leaf looks behind itself, and regula falsi refines the root, as in a leaf; the pixel is shaded
 * there, with a record of its own.  Without a sign change the ray caster's test from a decides, as for
 * a leaf.  Every pixel centre of c is finished: c is not queued.  Returns 0 (nothing done) when c's
 * range under its refined specialisation does not show the sheet. */
static int band_leaf(worker *w, const cell *c) {
    isf_renderer *r = w->r;
    int i0, i1, j0, j1;
    pixel_span(c->ua, c->ub, r->cam.width, &i0, &i1);
    pixel_span(c->va, c->vb, r->cam.height, &j0, &j1);
    double ta, tb;
    cell_t(r, c->level, c->index, &ta, &tb);
    isf_raa f; /* (its test's range, kept; else evaluated again: the same doubles) */
    if (!band_kept(w, c->spec, c->ua, c->ub, c->va, c->vb, ta, tb, &f)) raa_over(w, c->spec, c->ua, c->ub, c->va, c->vb, ta, tb, &f);
    double wu, wv, wt, foot;
    cell_extents(r, c, &wu, &wv, &wt, &foot);
    if (!band_of(r, &f, wt, c->ua, c->ub, c->va, c->vb, ta, tb)) return 0;
    w->c.band_leaves++;
    double u0 = 0.5 * ((double)c->ua + c->ub), ue = 0.5 * ((double)c->ub - c->ua);
    double v0 = 0.5 * ((double)c->va + c->vb), ve = 0.5 * ((double)c->vb - c->va);
    double t0 = 0.5 * (ta + tb), te = 0.5 * (tb - ta);
    /* k and the rounding of m and of the band's ends, a few ulps of the magnitudes */
    double k = f.k + 0x1p-49 * (fabs(f.c) + fabs(f.u) + fabs(f.v) + fabs(f.t) + f.k);
    double d0[3];
    ray_dir(r, u0, v0, d0);
    double step = r->opt.leaf_depth * t0 * r->pu_len / norm3(d0); /* a leaf depth, in t */
    /* The pixels ISF_POINT_LANES at a time, in order, side by side (the batched point and value kernels):
     * each lane's steps, root and shading are those it has alone.  A batch is evaluated under c's
     * specialisation where every lane's point lies in c, else under c's column's (which holds there too:
     * the same doubles). */
    enum { L = ISF_POINT_LANES };
    int np = (i1 - i0) * (j1 - j0);
    for (int first = 0; first < np; first += L) {
        int n = np - first < L ? np - first : L;
        double pu[L], pv[L], d[L][3], a[L], b[L], a0[L], fa[L], fb[L], h[L], end[L];
        int nstep[L], q[L], go[L];
        for (int l = 0; l < n; l++) {
            int i = i0 + (first + l) % (i1 - i0), j = j0 + (first + l) / (i1 - i0);
            pu[l] = i + 0.5, pv[l] = j + 0.5;
            ray_dir(r, pu[l], pv[l], d[l]);
            double m = f.c + f.u * ((pu[l] - u0) / ue) + f.v * ((pv[l] - v0) / ve);
            double e0 = (-m - k) / f.t, e1 = (-m + k) / f.t;
            if (e0 > e1) {
                double x = e0;
                e0 = e1, e1 = x;
            }
            /* the band, a little wider (where the form shows f's sign), from within c */
            double pad = 1e-6 * (e1 - e0) + 1e-12;
            e0 -= pad, e1 += pad;
            a[l] = e0 > -1 ? t0 + te * e0 : ta, b[l] = t0 + te * e1;
            if (!(a[l] >= ta)) a[l] = ta;
            if (!(a[l] <= tb)) a[l] = tb; /* (the band behind c: the form says nothing there) */
            if (!(b[l] <= a[l] + (BAND_DEPTH + 1) * step)) b[l] = a[l] + (BAND_DEPTH + 1) * step;
            if (!(b[l] <= r->t_far)) b[l] = r->t_far;
            /* the first sign change, a leaf depth (or less) a step */
            fa[l] = fb[l] = NAN, a0[l] = a[l] < b[l] ? a[l] : ta;
            go[l] = a[l] < b[l];
            if (go[l]) {
                nstep[l] = (int)ceil((b[l] - a[l]) / step);
                if (nstep[l] < 1) nstep[l] = 1;
                end[l] = b[l], h[l] = (b[l] - a[l]) / nstep[l], q[l] = 1;
            }
        }
        /* f at each lane's a, then its steps, a round a step */
        for (int round = 0;; round++) {
            double dd[L][3], tt[L], ff[L];
            int who[L], m = 0, inside = 1;
            for (int l = 0; l < n; l++) {
                if (!go[l]) continue;
                if (round > 0) {
                    if (isnan(fa[l]) || q[l] > nstep[l]) {
                        go[l] = 0;
                        continue;
                    }
                    b[l] = q[l] == nstep[l] ? end[l] : a[l] + h[l];
                }
                double t = round > 0 ? b[l] : a[l];
                for (int kk = 0; kk < 3; kk++) dd[m][kk] = d[l][kk];
                tt[m] = t;
                inside &= t <= tb;
                who[m++] = l;
            }
            if (!m) break;
            values_at(w, inside ? c->spec : c->col, m, (const double (*)[3])dd, tt, ff);
            for (int e = 0; e < m; e++) {
                int l = who[e];
                if (round == 0) {
                    fa[l] = ff[e];
                    continue;
                }
                fb[l] = ff[e];
                if (isnan(fb[l]) || (fa[l] < 0) != (fb[l] < 0)) {
                    go[l] = 0;
                    continue;
                }
                a[l] = b[l], fa[l] = fb[l], q[l]++;
            }
        }
        /* the roots of the lanes with a sign change; the others decided by the ray caster's test */
        double ra[L], rb[L], rfa[L], rfb[L], tol[L], dd[L][3], t[L];
        int who[L], m = 0, inside = 1;
        for (int l = 0; l < n; l++) {
            if (isnan(fa[l]) || isnan(fb[l]) || (fa[l] < 0) == (fb[l] < 0)) {
                /* (no root in front of a0: f's form has one sign there in c) */
                cell px = *c;
                px.ua = (float)(pu[l] - 0.5), px.ub = (float)(pu[l] + 0.5), px.va = (float)(pv[l] - 0.5), px.vb = (float)(pv[l] + 0.5);
                w->c.band_searches++;
                /* a leaf's probes from a0 on, and f's valley there (valley_or_search) */
                double qt[6], qf[6], troot;
                if (leaf_probes(w, c, ta, tb, d[l], a0[l], step, qt, qf) < 5 || (qf[4] < 0) != (qf[0] < 0)) {
                    search_behind(w, &px, pu[l], pv[l], d[l], a0[l]);
                    continue;
                }
                if (valley_or_search(w, &px, pu[l], pv[l], d[l], ta, tb, a0[l], step, qt, qf, &troot)) {
                    double xr[3];
                    for (int kk = 0; kk < 3; kk++) xr[kk] = r->cam.o[kk] + troot * d[l][kk];
                    double var = fabs(f.u) * (0.5 / ue) + fabs(f.v) * (0.5 / ve) + fabs(f.t) * 0.5 * (step / te) + f.k;
                    shade_cell_at(w, &px, spec_over(w, c, ta, tb, troot, troot), xr, var);
                }
                continue;
            }
            ra[m] = a[l], rb[m] = b[l], rfa[m] = fa[l], rfb[m] = fb[l], tol[m] = 1e-3 * (b[l] - a[l]);
            for (int kk = 0; kk < 3; kk++) dd[m][kk] = d[l][kk];
            inside &= b[l] <= tb; /* (the spec of [a, b]) */
            who[m++] = l;
        }
        if (!m) continue;
        refine_roots(w, inside ? c->spec : c->col, m, (const double (*)[3])dd, ra, rb, rfa, rfb, tol, 8, t);
        double x[L][3], out[L][4];
        inside = 1;
        for (int e = 0; e < m; e++) {
            for (int kk = 0; kk < 3; kk++) x[e][kk] = r->cam.o[kk] + t[e] * dd[e][kk];
            inside &= t[e] <= tb;
        }
        points_at(w, inside ? c->spec : c->col, m, (const double (*)[3])x, out);
        for (int e = 0; e < m; e++) {
            int l = who[e];
            /* its variance: the radius of f's form over the pixel's part of c, in the bracket of its
             * root (the <f> of such a box, as a leaf's is of its own) */
            double var = fabs(f.u) * (0.5 / ue) + fabs(f.v) * (0.5 / ve) + fabs(f.t) * 0.5 * ((rb[e] - ra[e]) / te) + f.k;
            fill_pixels(r, pu[l] - 0.5, pu[l] + 0.5, pv[l] - 0.5, pv[l] + 0.5, shade_point(w, x[e], out[e] + 1, var));
        }
    }
    return 1;
}

/* The ray of c's pixel at (u0, v0) (direction d) from c's front ta on (c's depths [ta, tb], len a leaf
 * depth), whose probes pt, pf (5: at ta and 1, 2, 4 and 8 leaf depths behind) show no sign change: f's
 * valley there (valley_of), with a probe 16 leaf depths behind where the least |f| is at the last two,
 * and one a leaf depth in front (unspecialised: nothing is known to hold there) where it is at the
 * first two.  A sign change at the valley is refined: returns 1 with *t.  Else the ray caster's test
 * decides from ta on (search_behind), first testing the interval of 1/16 footprint about the valley,
 * which, if it passes, is the hit: returns 0. */
static int valley_or_search(worker *w, const cell *c, double u0, double v0, const double d[3], double ta, double tb,
                            double t_start, double len, double *pt, double *pf, double *t) {
    isf_renderer *r = w->r;
    int np = 5, m = 0;
    double ts = 0, fs = NAN;
    {
        for (int q = 1; q < np; q++)
            if (fabs(pf[q]) < fabs(pf[m])) m = q;
        double t5 = t_start + 16 * len;
        if (m >= 3 && t5 <= r->t_far) {
            pt[5] = t5, pf[5] = value_at(w, spec_over(w, c, ta, tb, t5, t5), d, t5);
            if (!isnan(pf[5]) && (pf[5] < 0) == (pf[0] < 0)) {
                np = 6;
                if (fabs(pf[5]) < fabs(pf[m])) m = 5;
            }
        }
        const double *qt = pt, *qf = pf;
        double ft[6], ff[6];
        if (m <= 1) {
            ft[0] = t_start - len, ff[0] = value_at(w, PLAIN, d, t_start - len);
            for (int q = 0; q < 5; q++) ft[q + 1] = pt[q], ff[q + 1] = pf[q];
            if (!isnan(ff[0]) && (ff[0] < 0) == (pf[0] < 0)) {
                qt = ft, qf = ff, np = 6;
                m = fabs(ff[0]) <= fabs(pf[m]) ? 0 : m + 1; /* (the first of least |f|) */
            }
        }
        if (!valley_of(w, c, d, ta, tb, qt, qf, np, m, &ts, &fs)) ts = 0;
        if (!(ts >= t_start)) ts = 0; /* (in front of it nothing lies: everything there was excluded) */
    }
    if (ts > 0 && (fs < 0) != (pf[0] < 0)) {
        /* a root at the valley: in front of ts, from the probe before it */
        int q = 0;
        while (q + 1 < 5 && pt[q + 1] < ts) q++;
        *t = refine_root(w, spec_over(w, c, ta, tb, pt[q], ts), d, pt[q], ts, pf[q], fs, 1e-3 * len, 8);
        return 1;
    }
    /* the ray's interval of 1/16 footprint (the search's tolerance) about the valley, tested first */
    double h = 0.5 / 16 * ts * r->pu_len;
    int touch = ts > 0 && ts + h <= r->t_far;
    search_behind_touch(w, c, u0, v0, d, t_start, touch ? ts : 0.0, h, touch ? spec_over(w, c, ta, tb, ts - h, ts + h) : 0);
    return 0;
}

static void render_cell(worker *w, const cell *c, int leaf) {
    isf_renderer *r = w->r;
    int i0, i1, j0, j1;
    pixel_span(c->ua, c->ub, r->cam.width, &i0, &i1);
    pixel_span(c->va, c->vb, r->cam.height, &j0, &j1);
    if (i0 >= i1 || j0 >= j1) return; /* no pixel centre inside: nothing to show */
    double ta, tb;
    cell_t(r, c->level, c->index, &ta, &tb);
    double u0 = 0.5 * ((double)c->ua + c->ub), v0 = 0.5 * ((double)c->va + c->vb), t0 = 0.5 * (ta + tb);
    uint32_t spec = c->spec; /* holds at the point shaded: the cell's centre, or where its pixel's ray meets f */
    if (leaf && r->opt.refine_leaves && i1 == i0 + 1 && j1 == j0 + 1) {
        u0 = i0 + 0.5;
        v0 = j0 + 0.5;
        double d[3];
        for (int i = 0; i < 3; i++) d[i] = u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i];
        /* Every depth in front of the leaf was excluded, so the first root along this ray lies at
         * ta or behind; as ranges are conservative, a leaf that passes its test often lies a little in
         * front of the surface.  Look for the sign change in the leaf, then in 1, 2 and 4 leaf depths
         * behind it. */
        /* (inside the leaf, [ta, tb], its own specialisation holds, and prunes more than its column's;
         * behind it a t-ancestor's may; the values are the same doubles either way) */
        double len = tb - ta, pt[6], pf[6];
        int np = leaf_probes(w, c, ta, tb, d, ta, len, pt, pf);
        int found = np >= 2 && (pf[np - 1] < 0) != (pf[0] < 0);
        if (found) {
            double a = pt[np - 2], b = pt[np - 1];
            t0 = refine_root(w, spec_over(w, c, ta, tb, a, b), d, a, b, pf[np - 2], pf[np - 1], 1e-3 * len, 8);
        }
        if (!found && r->opt.refine_leaves >= 2) {
            /* No sign change near the leaf: the pixel's ray may graze the surface, meet it farther
             * behind, or miss it (a leaf that passes its test is only "may hold the surface").  The
             * ray caster's test from the leaf on decides: shaded at the first root, or background;
             * so that the finished image covers what the ray caster's does.  It runs where the leaves
             * miss the surface: at silhouettes, and where it has detail finer than a pixel.  In a
             * batch (w->defer) the searches wait for its end and run side by side (finish_leaves). */
            if (np < 5) {
                search_behind(w, c, u0, v0, d, ta);
                return;
            }
            if (!valley_or_search(w, c, u0, v0, d, ta, tb, ta, len, pt, pf, &t0)) return;
        }
        if (!(t0 >= ta && t0 <= tb)) spec = spec_over(w, c, ta, tb, t0, t0); /* behind the leaf */
    }
    double x[3];
    for (int i = 0; i < 3; i++) x[i] = r->cam.o[i] + t0 * (u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i]);
    shade_cell_at(w, c, spec, x, c->var);
}

/* Whether c's image rectangle holds a pixel centre: a cell without one shows nothing, nor does any
 * cell inside it. */
static int shows_a_pixel(const isf_renderer *r, const cell *c) {
    /* (a cell of the image at least a pixel wide and high holds one: [u - 1/2, u' - 1/2) an integer) */
    if ((double)c->ub - c->ua >= 1.0 && (double)c->vb - c->va >= 1.0) return 1;
    int i0, i1, j0, j1;
    pixel_span(c->ua, c->ub, r->cam.width, &i0, &i1);
    pixel_span(c->va, c->vb, r->cam.height, &j0, &j1);
    return i0 < i1 && j0 < j1;
}

/* x's biased binary exponent (ilogb(x) + 1023 for a normal x), without a call */
static inline int exponent_of(double x) {
    uint64_t b;
    memcpy(&b, &x, sizeof b);
    return (int)((b >> 52) & 0x7ff);
}

/* A child that passed its test, or that marching found: render it (a band leaf: finish its pixels),
 * then queue it unless it is a leaf. */
static void accept(worker *w, cell *c) {
    isf_renderer *r = w->r;
    /* its k-d level: the widths are the image's halved an exact number of times, so the halvings are
     * the differences of the binary exponents (of normal doubles: no subnormal width is made) */
    uint32_t depth = c->level + (uint32_t)(exponent_of((double)r->cam.width) - exponent_of((double)c->ub - c->ua)) +
                     (uint32_t)(exponent_of((double)r->cam.height) - exponent_of((double)c->vb - c->va));
    if (depth > w->c.max_level) w->c.max_level = depth;
    if (c->level > w->c.max_t_level) w->c.max_t_level = c->level;
    int leaf = (c->ub - c->ua) <= 1.0f && (c->vb - c->va) <= 1.0f; /* (first at most a pixel, then thin) */
    if (leaf && r->opt.leaf_depth > 0 && c->level < MAX_LEVEL) {
        double wu, wv, wt, foot;
        cell_extents(r, c, &wu, &wv, &wt, &foot);
        leaf = 2 * wt <= r->opt.leaf_depth * foot;
    }
    if (!leaf && c->band && band_leaf(w, c)) {
        w->c.leaves++;
        return;
    }
    if (leaf) {
        render_cell(w, c, 1);
        w->c.leaves++;
        return;
    }
    /* Queued, it is rendered when a snapshot needs its pixels (show_queued), if it is still queued
     * then: its children render their own, and a render that no one looks at before it ends never
     * shades its inner cells (half of the sphere's point evaluations). */
    c->shown = 0;
    if (!queue_push(w, c)) render_cell(w, c, 0); /* (full: it stays as it is) */
}

/* The snapshot's part of accept: a queued cell not shown yet is rendered, as accept would have. */
static void show_cell(worker *w, cell *c) {
    if (c->shown) return;
    render_cell(w, c, 0);
    c->shown = 1;
}
void show_queued(isf_renderer *r) {
    if (r->opt.method != ISF_METHOD_PROGRESSIVE) return;
    for (int i = 0; i < r->nworkers; i++) queue_each(&r->w[i], show_cell);
}

static void after_march(worker *w, cell *c, int found);
/* A child that failed its test: march behind it; paint the background where nothing is found. */
static void reject(worker *w, cell *c) { after_march(w, c, march(w, c)); }

/* Halves c in the image plane (along u, or else v) and processes both halves, side by side: each that
 * passes its test is accepted, each that fails is marched behind. */
static void halve(const cell *c, int along_u, cell *a, cell *b) {
    *a = *b = *c;
    a->band = b->band = 0, a->empty = b->empty = 0, a->axis = b->axis = 0; /* (untested) */
    if (along_u) {
        float m = 0.5f * (c->ua + c->ub);
        a->ub = m;
        b->ua = m;
    } else {
        float m = 0.5f * (c->va + c->vb);
        a->vb = m;
        b->va = m;
    }
}
/* Whether a half's parent excluded it (excluded, cell.empty's bit for it), counted: the half is then
 * not tested (it holds no root). */
static int excluded_half(worker *w, int excluded) {
    if (excluded) w->c.halves_excluded++;
    return excluded != 0;
}
/* test_child of h, unless its parent's form excluded it (excluded: 0 returned, untested). */
static int test_unless(worker *w, cell *h, int excluded) { return excluded_half(w, excluded) ? 0 : test_child(w, h); }

/* A half: tested, then accepted or marched behind; marched behind untested when its parent's form
 * excluded it (excluded); dropped untested without a pixel centre (nothing in it shows). */
static void process_half(worker *w, cell *h, int excluded) {
    if (!shows_a_pixel(w->r, h)) return;
    if (test_unless(w, h, excluded)) accept(w, h);
    else reject(w, h);
}
/* c halved along u (else v); empty: the halves c's form excludes (cell.empty, for this split). */
static void split_in_plane(worker *w, const cell *c, int along_u, int empty) {
    cell a, b;
    halve(c, along_u, &a, &b);
    process_half(w, &a, empty & 1);
    process_half(w, &b, empty & 2);
}

/* A cell whose march was cut (march returned 2) at c->index, everything in front excluded: one that
 * covers at most a pixel is decided by the ray caster's test along that pixel's ray from there (shaded
 * at the first root, or background); a larger one is halved in the image plane and each half processed
 * from there (its ranges are tighter). */
static void march_cut(worker *w, cell *c) {
    isf_renderer *r = w->r;
    int i0, i1, j0, j1;
    pixel_span(c->ua, c->ub, r->cam.width, &i0, &i1);
    pixel_span(c->va, c->vb, r->cam.height, &j0, &j1);
    if (i0 >= i1 || j0 >= j1) return; /* no pixel centre: nothing to decide */
    if ((c->ub - c->ua) <= 1.0f && (c->vb - c->va) <= 1.0f) {
        double ta, tb, t, d[3], u0 = i0 + 0.5, v0 = j0 + 0.5;
        float var;
        cell_t(r, c->level, c->index, &ta, &tb);
        for (int i = 0; i < 3; i++) d[i] = u0 * r->cam.pu[i] + v0 * r->cam.pv[i] + r->cam.pt[i];
        w->c.leaves++;
        if (first_root(w, c->col, u0, v0, ROOT_LEAF, d, ta, &t, &var)) {
            double x[3];
            for (int i = 0; i < 3; i++) x[i] = r->cam.o[i] + t * d[i];
            shade_cell_at(w, c, c->col, x, var);
        } else {
            fill_pixels(r, c->ua, c->ub, c->va, c->vb, 0);
        }
        return;
    }
    split_in_plane(w, c, (c->ub - c->ua) >= (c->vb - c->va), 0);
}

/* What follows a march behind c that returned found. */
static void after_march(worker *w, cell *c, int found) {
    if (found == 1)
        accept(w, c);
    else if (found == 2)
        march_cut(w, c);
    else
        fill_pixels(w->r, c->ua, c->ub, c->va, c->vb, 0);
}

/* How an iteration splits c (split_axis, eq. 9): 'u' or 'v' in the image plane, 't' in depth; 0 for a
 * cell at the level cap that covers at most a pixel: a leaf, counted, and rendered as it is unless a
 * snapshot has shown it. */
static int split_of(worker *w, const cell *c) {
    int along = c->axis ? axis_of_code(c->axis) : split_axis(w->r, c); /* (its test's, where known: the same) */
    if (!along) {
        w->c.leaves++;
        if (!c->shown) render_cell(w, c, 0);
    }
    return along;
}

/* The two children of a t-split of c: the front occludes the back. */
static void split_in_t(worker *w, const cell *c, cell *front, cell *back) {
    *front = *back = *c;
    front->band = back->band = 0, front->empty = back->empty = 0, front->axis = back->axis = 0; /* (untested) */
    front->tnode = back->tnode = tnode_split(w, c);
    front->level = back->level = c->level + 1;
    front->index = 2 * c->index;
    back->index = 2 * c->index + 1;
}

/* One iteration: the cell c, taken from the top of the queue, split (eq. 9), its children processed. */
void iterate(worker *w, cell c) {
    bands_reset(w);
    w->c.iterations++;
    int along = split_of(w, &c);
    if (!along) return;
    if (along != 't') {
        split_in_plane(w, &c, along == 'u', c.empty);
    } else {
        cell front, back;
        split_in_t(w, &c, &front, &back);
        /* the back is looked at only when the front is empty; a half c's form excludes is not tested */
        if (test_unless(w, &front, c.empty & 1)) accept(w, &front);
        else if (test_unless(w, &back, c.empty & 2)) accept(w, &back);
        else reject(w, &back);
    }
}

/* n cells taken from the queue together (a batched kernel): each is iterated as iterate does, but the
 * tests of the children of the unspecialised ones are batched: both halves of an image-plane split and
 * the front of a t-split in one call, then the backs whose front is empty in another.  The same tests
 * with the same results and counters as one cell at a time (a cell's test depends on the cell alone);
 * only the order of the work changes, within the batch (and the order in which specialisations are
 * interned).  Without a batched specialised kernel, a specialised cell is iterated alone. */
void iterate_batch(worker *w, cell *c, int n) {
    cell kids[2 * BATCH_CELLS];
    int along[BATCH_CELLS], hit[2 * BATCH_CELLS], shown[2 * BATCH_CELLS];
    cell *test[2 * BATCH_CELLS];
    int ntest = 0;
    bands_reset(w);
    for (int i = 0; i < n; i++) {
        if (c[i].spec != PLAIN && !w->r->raa_batch_spec) {
            iterate(w, c[i]);
            along[i] = 0;
            continue;
        }
        w->c.iterations++;
        along[i] = split_of(w, &c[i]);
        cell *a = &kids[2 * i], *b = &kids[2 * i + 1];
        if (along[i] == 'u' || along[i] == 'v') {
            halve(&c[i], along[i] == 'u', a, b);
            shown[2 * i] = shows_a_pixel(w->r, a);
            shown[2 * i + 1] = shows_a_pixel(w->r, b);
            for (int h = 0; h < 2; h++) {
                hit[2 * i + h] = 0;
                if (!shown[2 * i + h]) continue;
                if (!excluded_half(w, c[i].empty & (1 << h))) test[ntest++] = &kids[2 * i + h]; /* (else marched behind) */
            }
        } else if (along[i] == 't') {
            split_in_t(w, &c[i], a, b);
            hit[2 * i] = hit[2 * i + 1] = 0;
            if (!excluded_half(w, c[i].empty & 1)) test[ntest++] = a;
        }
    }
    int got[2 * BATCH_CELLS];
    if (ntest) test_children(w, test, ntest, got);
    for (int j = 0; j < ntest; j++) hit[test[j] - kids] = got[j];
    /* the backs of the empty fronts */
    ntest = 0;
    for (int i = 0; i < n; i++)
        if (along[i] == 't' && !hit[2 * i]) {
            if (!excluded_half(w, c[i].empty & 2)) test[ntest++] = &kids[2 * i + 1];
        }
    if (ntest) test_children(w, test, ntest, got);
    for (int j = 0; j < ntest; j++) hit[test[j] - kids] = got[j];
    /* the marches behind the children that failed, side by side */
    int found[2 * BATCH_CELLS], nm = 0;
    cell *marching[2 * BATCH_CELLS];
    for (int i = 0; i < n; i++) {
        if (along[i] == 'u' || along[i] == 'v') {
            if (shown[2 * i] && !hit[2 * i]) marching[nm++] = &kids[2 * i];
            if (shown[2 * i + 1] && !hit[2 * i + 1]) marching[nm++] = &kids[2 * i + 1];
        } else if (along[i] == 't' && !hit[2 * i] && !hit[2 * i + 1]) {
            marching[nm++] = &kids[2 * i + 1];
        }
    }
    int marched[2 * BATCH_CELLS];
    if (nm) march_batch(w, marching, nm, marched);
    for (int q = 0; q < nm; q++) found[marching[q] - kids] = marched[q];
    /* the leaves' searches from the leaf on wait for the end of the batch, side by side */
    w->defer = 1;
    for (int i = 0; i < n; i++) {
        cell *a = &kids[2 * i], *b = &kids[2 * i + 1];
        if (along[i] == 'u' || along[i] == 'v') {
            if (shown[2 * i]) {
                if (hit[2 * i]) accept(w, a);
                else after_march(w, a, found[2 * i]);
            }
            if (shown[2 * i + 1]) {
                if (hit[2 * i + 1]) accept(w, b);
                else after_march(w, b, found[2 * i + 1]);
            }
        } else if (along[i] == 't') {
            if (hit[2 * i]) accept(w, a);
            else if (hit[2 * i + 1]) accept(w, b);
            else after_march(w, b, found[2 * i + 1]);
        }
    }
    finish_leaves(w);
    w->defer = 0;
}

/* The first iteration's set-up: the root cell (the whole frustum). */
void start_progressive(worker *w) {
    isf_renderer *r = w->r;
    cell root = {.ua = 0.0f, .ub = (float)r->cam.width, .va = 0.0f, .vb = (float)r->cam.height, .var = 0.0f,
                 .spec = r->root_spec, .col = r->root_spec, .tnode = 0, .index = 0, .level = 0};
    bands_reset(w);
    if (test_child(w, &root)) accept(w, &root);
}
