/*
 * One coordinate of a cell's rAA coordinates (eq. 7 and 8), without a branch: isf_cell_coords
 * (runtime/camera.c) and its batch form isf_raa_cell_coords_n (runtime/raa_lanes.c) are this one
 * definition, so a box gets the same doubles alone and in a batch.
 */
#ifndef ISF_CELL_COORDS_H
#define ISF_CELL_COORDS_H

#include "isf/render.h"
#include "raa_rules.h"

/* Coordinate i of the cell [ua, ub] x [va, vb] x [ta, tb] into *x, its hull neutral; an affine top where a
 * coefficient is not finite or k is not >= 0, as isf_raa_make makes it. */
ALWAYS_INLINE void cell_coord(const isf_camera *cam, int i, double ua, double ub, double va, double vb, double ta,
                              double tb, isf_raa *x) {
    double u0 = 0.5 * (ua + ub), ue = 0.5 * (ub - ua);
    double v0 = 0.5 * (va + vb), ve = 0.5 * (vb - va);
    double t0 = 0.5 * (ta + tb), te = 0.5 * (tb - ta);
    /* x = o + t0 D0 + t0 ue pu eu + t0 ve pv ev + te D0 et, D0 = u0 pu + v0 pv + pt (eq. 7); the products
     * te ue and te ve of the symbols go to k (eq. 8). */
    double a = u0 * cam->pu[i], b = v0 * cam->pv[i];
    double d0 = a + b + cam->pt[i];
    double m = fabs(a) + fabs(b) + fabs(cam->pt[i]); /* D0 is off by at most 2U m */
    double c0 = t0 * d0;
    x->c = cam->o[i] + c0;
    x->u = t0 * ue * cam->pu[i];
    x->v = t0 * ve * cam->pv[i];
    x->t = te * d0;
    double k = fabs(te * ue * cam->pu[i]) + fabs(te * ve * cam->pv[i]);
    /* Rounding: every term computed here is off by a few ulps of its size, and the midpoints and
     * half-widths (u0, ue, ...) by one; 8 U of the magnitudes covers them (with the exact points of the
     * cell, whose u, v, t lie in the intervals given). */
    double mag = fabs(x->c) + fabs(cam->o[i]) + fabs(c0) + (fabs(t0) + fabs(te)) * m + fabs(x->u) + fabs(x->v) +
                 fabs(x->t) + k;
    x->k = up(k + 8 * U * mag);
    set_neutral(x); /* (its range: the affine range) */
    affine_top_unless_finite(x, !(x->k >= 0.0)); /* (make_raa's test, without its branch) */
}

#endif
