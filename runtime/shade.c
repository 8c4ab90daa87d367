/*
 * Shading (section 2.4): Blinn-Phong, two-sided, at a point with the point kernel's gradient; a shaded
 * point becomes a shading record (records.c).
 */
#include "render_internal.h"

#include <float.h>
#include <math.h>

/* The colour (Blinn-Phong, two-sided) of the point x with the gradient g, and the unit normal (0 when
 * the gradient is unusable). */
PROFILED void shade_color(const isf_renderer *r, const double x[3], const double g[3], float rgb[3], float normal[3]) {
    double to_eye[3] = {r->cam.o[0] - x[0], r->cam.o[1] - x[1], r->cam.o[2] - x[2]};
    double dist = norm3(to_eye);
    double V[3];
    for (int i = 0; i < 3; i++) V[i] = dist > 0 ? to_eye[i] / dist : -r->cam.forward[i];
    double gl = norm3(g);
    double n[3] = {0, 0, 0};
    double ns[3];
    if (gl > 0 && isfinite(gl)) {
        for (int i = 0; i < 3; i++) n[i] = g[i] / gl;
        double s = dot3(n, V) < 0 ? -1.0 : 1.0; /* two-sided: the side that faces the eye */
        for (int i = 0; i < 3; i++) ns[i] = s * n[i];
    } else {
        for (int i = 0; i < 3; i++) ns[i] = V[i]; /* no usable gradient: face the eye */
    }
    double diff = dot3(ns, r->light);
    if (diff < 0) diff = 0;
    double spec = 0;
    if (r->shade.specular > 0 && diff > 0) {
        double h[3] = {r->light[0] + V[0], r->light[1] + V[1], r->light[2] + V[2]};
        double hl = norm3(h);
        double nh = hl > 0 ? dot3(ns, h) / hl : 0;
        if (nh > 0) spec = r->shade.specular * pow(nh, r->shade.shininess);
    }
    for (int i = 0; i < 3; i++) {
        double c = r->shade.albedo[i] * (r->shade.ambient + diff * r->shade.light_color[i]) + spec * r->shade.light_color[i];
        rgb[i] = isfinite(c) ? (float)c : 0.0f;
        if (normal) normal[i] = (float)n[i];
    }
}

/* Shades the point x with the gradient g; writes a record. */
PROFILED uint32_t shade_point(worker *w, const double x[3], const double g[3], double variance) {
    isf_renderer *r = w->r;
    uint32_t idx = rec_new(w);
    if (idx == 0) return 0;
    record *rec = rec_at(r, idx);
    shade_color(r, x, g, rec->rgb, rec->normal);
    double to_eye[3] = {r->cam.o[0] - x[0], r->cam.o[1] - x[1], r->cam.o[2] - x[2]};
    rec->depth = (float)norm3(to_eye);
    rec->variance = variance < FLT_MAX ? (float)variance : FLT_MAX; /* (inf, NaN and beyond a float too) */
    return idx;
}
