/*
 * One coordinate of a cell's rAA coordinates (eq. 7 and 8), without a branch: isf_cell_coords
 * (runtime/camera.c) and its batch form isf_raa_cell_coords_n (runtime/raa_lanes.c) are this one
 * definition, so a box gets the same doubles alone and in a batch.
 */
#ifndef ISF_CELL_COORDS_H
#define ISF_CELL_COORDS_H

#include "isf/render.h"
#include "raa_rules.h"

/* Coordinate i of the cell whose midpoints and half-widths are u0, ue, v0, ve, t0, te, into the
 * coefficients r[0..4] (c, u, v, t, k) of an isf_raa with a neutral hull; an affine top (NaN centre,
 * infinite k) where a coefficient is not finite, as isf_raa_make makes it. */
ALWAYS_INLINE void cell_coord(const isf_camera *cam, int i, double u0, double ue, double v0, double ve, double t0,
                              double te, double r[5]) {
    /* x = o + t0 D0 + t0 ue pu eu + t0 ve pv ev + te D0 et, D0 = u0 pu + v0 pv + pt (eq. 7); the products
     * te ue and te ve of the symbols go to k (eq. 8). */
    double a = u0 * cam->pu[i], b = v0 * cam->pv[i];
    double d0 = a + b + cam->pt[i];
    double m = fabs(a) + fabs(b) + fabs(cam->pt[i]); /* D0 is off by at most 2U m */
    double c0 = t0 * d0;
    double c = cam->o[i] + c0;
    double u = t0 * ue * cam->pu[i];
    double v = t0 * ve * cam->pv[i];
    double t = te * d0;
    double k = fabs(te * ue * cam->pu[i]) + fabs(te * ve * cam->pv[i]);
    /* Rounding: every term computed here is off by a few ulps of its size, and the midpoints and
     * half-widths (u0, ue, ...) by one; 8 U of the magnitudes covers them (with the exact points of the
     * cell, whose u, v, t lie in the intervals given). */
    double mag = fabs(c) + fabs(cam->o[i]) + fabs(c0) + (fabs(t0) + fabs(te)) * m + fabs(u) + fabs(v) + fabs(t) + k;
    k = up(k + 8 * U * mag);
    /* make_raa's test: top where a coefficient is not finite or k is not >= 0 */
    int bad = !(fabs(c) + (fabs(u) + fabs(v) + fabs(t) + k) < INFINITY) | !(k >= 0.0);
    r[0] = bad ? NAN : c;
    r[1] = bad ? 0.0 : u;
    r[2] = bad ? 0.0 : v;
    r[3] = bad ? 0.0 : t;
    r[4] = bad ? INFINITY : k;
}

#endif
