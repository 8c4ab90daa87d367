/*
 * The camera of section 2.2 and the rAA coordinates of a cell (eqs. 4 to 8).
 */
#include "isf/render.h"
#include "cell_coords.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static void cross3(const double a[3], const double b[3], double r[3]) {
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
    r[0] = x, r[1] = y, r[2] = z;
}
static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }
static int finite3(const double a[3]) { return isfinite(a[0]) && isfinite(a[1]) && isfinite(a[2]); }

int isf_camera_make(const isf_view *view, isf_camera *cam, char *err, size_t errlen) {
    memset(cam, 0, sizeof *cam);
    if (!finite3(view->eye) || !finite3(view->target) || !finite3(view->up) || !isfinite(view->fov_deg)) {
        snprintf(err, errlen, "the camera has a non-finite coordinate");
        return -1;
    }
    if (!(view->fov_deg > 0 && view->fov_deg < 180)) {
        snprintf(err, errlen, "the field of view must lie between 0 and 180 degrees, not %g", view->fov_deg);
        return -1;
    }
    if (view->width < 1 || view->height < 1 || view->width > ISF_MAX_SIDE || view->height > ISF_MAX_SIDE ||
        (long)view->width * view->height > ISF_MAX_PIXELS) {
        snprintf(err, errlen, "an image of %d x %d pixels is not supported (each side 1 to %d, at most %ld pixels)",
                 view->width, view->height, ISF_MAX_SIDE, (long)ISF_MAX_PIXELS);
        return -1;
    }
    double f[3] = {view->target[0] - view->eye[0], view->target[1] - view->eye[1], view->target[2] - view->eye[2]};
    double fl = norm3(f);
    if (!(fl > 0) || !isfinite(fl)) {
        snprintf(err, errlen, "the camera's eye and target must be distinct points");
        return -1;
    }
    for (int i = 0; i < 3; i++) f[i] /= fl;
    /* right = forward x up; a world that is right-handed seen with y up has x to the left when one
     * looks along +z */
    double up[3] = {view->up[0], view->up[1], view->up[2]};
    double right[3];
    cross3(f, up, right);
    double rl = norm3(right), ul = norm3(up);
    if (!(rl > 1e-9 * ul) || !(ul > 0)) {
        /* up parallel to the view (or zero): take the world axis least parallel to the view */
        double axes[3][3] = {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}};
        int best = 0;
        for (int k = 1; k < 3; k++)
            if (fabs(dot3(axes[k], f)) < fabs(dot3(axes[best], f))) best = k;
        memcpy(up, axes[best], sizeof up);
        cross3(f, up, right);
        rl = norm3(right);
        cam->up_replaced = 1;
    }
    for (int i = 0; i < 3; i++) right[i] /= rl;
    double down[3];
    cross3(f, right, down); /* unit: f and right are orthonormal */
    double s = 2.0 * tan(view->fov_deg * (3.141592653589793 / 360.0)) / view->height; /* a pixel at depth 1 */
    for (int i = 0; i < 3; i++) {
        cam->o[i] = view->eye[i];
        cam->forward[i] = f[i];
        cam->pu[i] = right[i] * s;
        cam->pv[i] = down[i] * s;
        cam->pt[i] = f[i] - 0.5 * view->width * cam->pu[i] - 0.5 * view->height * cam->pv[i];
    }
    cam->width = view->width;
    cam->height = view->height;
    return 0;
}

void isf_cell_coords(const isf_camera *cam, double ua, double ub, double va, double vb, double ta, double tb,
                     isf_raa xyz[3]) {
    for (int i = 0; i < 3; i++) cell_coord(cam, i, ua, ub, va, vb, ta, tb, &xyz[i]); /* (cell_coords.h: the batch form's too) */
}
