// The reference renderer (ISF_METHOD_REFERENCE), the ground truth of the benchmark, against exact
// answers: the analytic sphere, a torus against a quartic solved independently, and thin features
// whose ends of interval have the same sign (a root finder that stops at the first short interval, or
// at the first sign change, gets them wrong).
#include "render_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

using namespace isf;
using namespace isf::test;

namespace {

// The real roots in [lo, hi] of the polynomial c[0] + c[1] t + ... + c[n] t^n, sorted: the roots of its
// derivative split [lo, hi] into intervals where it is monotonic, each bisected where it changes sign.
std::vector<double> poly_roots(const std::vector<long double>& c, double lo, double hi) {
    auto eval = [&](long double t) {
        long double v = 0;
        for (size_t k = c.size(); k-- > 0;) v = v * t + c[k];
        return v;
    };
    std::vector<double> cuts{lo};
    if (c.size() > 2) {
        std::vector<long double> d;
        for (size_t k = 1; k < c.size(); k++) d.push_back(c[k] * (long double)k);
        for (double r : poly_roots(d, lo, hi)) cuts.push_back(r);
    }
    cuts.push_back(hi);
    std::vector<double> roots;
    for (size_t i = 0; i + 1 < cuts.size(); i++) {
        long double a = cuts[i], b = cuts[i + 1], fa = eval(a), fb = eval(b);
        if (fa == 0) {
            if (roots.empty() || roots.back() != double(a)) roots.push_back(double(a));
            continue;
        }
        if ((fa < 0) == (fb < 0)) continue;
        for (int it = 0; it < 200 && b - a > 0; it++) {
            long double m = 0.5L * (a + b), fm = eval(m);
            if (m <= a || m >= b) break;
            if ((fm < 0) == (fa < 0)) a = m, fa = fm;
            else b = m;
        }
        roots.push_back(double(0.5L * (a + b)));
    }
    return roots;
}

long double dot(const long double a[3], const long double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

} // namespace

TEST_CASE("Reference: the sphere's depth to near machine precision, every pixel right", "[golden][reference]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    Rendered im = render(src, 200, 150, ISF_METHOD_REFERENCE);
    Compare c = compare_with_sphere(im);
    CHECK(im.stats.done);
    CHECK(c.missed == 0);
    CHECK(c.extra == 0);          // a pixel centre's ray is either in or out: no dilation at all
    CHECK(c.max_depth_err < 1e-4); // the buffer's depth is a float: 6e-8 relative

    // in double precision, through isf_renderer_pick: the first root to ~1e-14 relative
    SceneRenderer sr(src, 200, 150, ISF_METHOD_REFERENCE);
    const isf_camera& cam = *isf_renderer_camera(sr.r);
    double worst = 0;
    int hits = 0;
    for (double u = 0.25; u < 200; u += 3.7)
        for (double v = 0.25; v < 150; v += 2.9) {
            double dist, x[3];
            int hit = isf_renderer_pick(sr.r, u, v, &dist, x);
            // the analytic hit along the same ray
            double d[3];
            for (int k = 0; k < 3; k++) d[k] = u * cam.pu[k] + v * cam.pv[k] + cam.pt[k];
            double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            double b = (cam.o[0] * d[0] + cam.o[1] * d[1] + cam.o[2] * d[2]) / dl;
            double cc = cam.o[0] * cam.o[0] + cam.o[1] * cam.o[1] + cam.o[2] * cam.o[2] - 1;
            double disc = b * b - cc;
            bool exact_hit = disc > 0;
            if (std::fabs(disc) < 1e-9) continue; // tangent to within rounding: either answer is right
            CHECK(hit == int(exact_hit));
            if (hit && exact_hit) {
                double s = -b - std::sqrt(disc);
                worst = std::max(worst, std::fabs(dist - s) / s);
                hits++;
            }
        }
    CHECK(hits > 100);
    CHECK(worst < 1e-13);
    WARN("reference sphere: " << hits << " picks, worst relative depth error " << worst);
}

TEST_CASE("Reference: a torus against the roots of its quartic", "[golden][reference]") {
    // the torus of radii R = 1 and r = 0.35 around the z axis, seen at an angle so that rays pass
    // through the hole, graze the tube and cross it twice
    std::string src = R"(
let R = 1;
let r = 0.35;
surface = length([length([p.x, p.y, 0]) - R, 0, p.z]) - r;
camera { eye = [0.4, -3.0, 1.0]; target = [0, 0, 0]; up = [0, 0, 1]; fov = 45; }
image { width = 160; height = 120; }
)";
    const double R = 1, r = 0.35;
    SceneRenderer sr(src, 160, 120, ISF_METHOD_REFERENCE);
    Rendered im = sr.finish();
    const isf_camera& cam = im.cam;
    double pu = std::sqrt(cam.pu[0] * cam.pu[0] + cam.pu[1] * cam.pu[1] + cam.pu[2] * cam.pu[2]);
    long mismatched = 0, both = 0, through_hole = 0;
    double worst_px = 0, worst_rel = 0;
    for (int j = 0; j < im.h; j++)
        for (int i = 0; i < im.w; i++) {
            size_t p = size_t(j) * im.w + i;
            // (|x|^2 + R^2 - r^2)^2 - 4 R^2 (x^2 + y^2) along x = o + s d, |d| = 1: a quartic in s
            long double d[3], o[3] = {cam.o[0], cam.o[1], cam.o[2]};
            for (int k = 0; k < 3; k++) d[k] = (i + 0.5L) * cam.pu[k] + (j + 0.5L) * cam.pv[k] + cam.pt[k];
            long double dl = std::sqrt(dot(d, d));
            for (auto& x : d) x /= dl;
            long double od = dot(o, d), oo = dot(o, o), k0 = oo + R * R - r * r;
            // (s^2 + 2 od s + k0)^2 - 4R^2 ((ox + s dx)^2 + (oy + s dy)^2)
            long double axy = d[0] * d[0] + d[1] * d[1], bxy = 2 * (o[0] * d[0] + o[1] * d[1]), cxy = o[0] * o[0] + o[1] * o[1];
            std::vector<long double> c = {k0 * k0 - 4 * R * R * cxy, 4 * od * k0 - 4 * R * R * bxy,
                                          4 * od * od + 2 * k0 - 4 * R * R * axy, 4 * od, 1};
            std::vector<double> roots = poly_roots(c, 0, 20);
            bool exact = !roots.empty();
            bool cov = im.coverage[p] != 0;
            if (exact != cov) {
                mismatched++;
                continue;
            }
            if (exact && cov) {
                both++;
                if (roots.size() == 4) through_hole++; // in, out, and in again: the first root is the one
                double s = roots[0];
                worst_px = std::max(worst_px, std::fabs(im.depth[p] - s) / (s * pu));
                double dist;
                REQUIRE(isf_renderer_pick(sr.r, i + 0.5, j + 0.5, &dist, nullptr));
                worst_rel = std::max(worst_rel, std::fabs(dist - s) / s);
            }
        }
    INFO(both << " pixels on the torus, " << through_hole << " with four roots, " << mismatched << " mismatched");
    CHECK(both > 2000);
    CHECK(through_hole > 100);
    CHECK(mismatched == 0);
    CHECK(worst_px < 1e-4);
    CHECK(worst_rel < 1e-12);
    WARN("reference torus: worst depth error " << worst_px << " footprints (float buffer), " << worst_rel
                                             << " relative (double)");
}

TEST_CASE("Reference: thin features that an early exit would miss", "[golden][reference]") {
    // A shell 2e-7 thick: f > 0 on both sides of it, so the ends of any interval longer than the shell
    // have the same sign; and a sphere of radius 1e-4 (a twentieth of a pixel) in front of a big one.
    std::string src = R"(
surface = min(abs(length(p) - 1) - 1e-7, length(p - [0.3, 0.2, -1.5]) - 1e-4);
camera { eye = [0, 0, -4]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 40; }
image { width = 120; height = 90; }
)";
    SceneRenderer sr(src, 120, 90, ISF_METHOD_REFERENCE);
    Rendered im = sr.finish();
    Compare c = compare_with_sphere(im, nullptr, 1.0 - 1e-7);
    CHECK(c.missed == 0);
    CHECK(c.max_depth_err < 1e-4);
    // the small sphere: the ray from the eye through its centre
    const isf_camera& cam = *isf_renderer_camera(sr.r);
    const double ctr[3] = {0.3, 0.2, -1.5};
    // invert the camera: u, v of the centre's projection (pu, pv, forward are orthogonal)
    double rel[3] = {ctr[0] - cam.o[0], ctr[1] - cam.o[1], ctr[2] - cam.o[2]};
    double t = rel[0] * cam.forward[0] + rel[1] * cam.forward[1] + rel[2] * cam.forward[2];
    double q[3] = {rel[0] / t - cam.pt[0], rel[1] / t - cam.pt[1], rel[2] / t - cam.pt[2]};
    double pu2 = cam.pu[0] * cam.pu[0] + cam.pu[1] * cam.pu[1] + cam.pu[2] * cam.pu[2];
    double u = (q[0] * cam.pu[0] + q[1] * cam.pu[1] + q[2] * cam.pu[2]) / pu2;
    double v = (q[0] * cam.pv[0] + q[1] * cam.pv[1] + q[2] * cam.pv[2]) / pu2;
    double dist;
    REQUIRE(isf_renderer_pick(sr.r, u, v, &dist, nullptr));
    double to_centre = std::sqrt(rel[0] * rel[0] + rel[1] * rel[1] + rel[2] * rel[2]);
    CHECK(std::fabs(dist - (to_centre - 1e-4)) < 1e-10);
    WARN("thin features: shell depth error " << c.max_depth_err << " footprints, small sphere at " << dist);
}

TEST_CASE("Reference: supersampling smooths the silhouette, keeps the centre-ray AOVs", "[golden][reference]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    isf_render_options o;
    isf_render_options_default(&o);
    o.samples = 4;
    Rendered ss = render(src, 80, 60, ISF_METHOD_REFERENCE, &o);
    Rendered one = render(src, 80, 60, ISF_METHOD_REFERENCE);
    CHECK(ss.coverage == one.coverage);
    CHECK(ss.depth == one.depth);
    // pixels whose colour lies strictly between the background and the surface: the silhouette's
    long partial = 0, interior_same = 0, interior = 0;
    for (int j = 1; j + 1 < ss.h; j++)
        for (int i = 1; i + 1 < ss.w; i++) {
            size_t p = size_t(j) * ss.w + i;
            bool edge = false;
            for (auto q : {p - 1, p + 1, p - ss.w, p + ss.w}) edge |= one.coverage[q] != one.coverage[p];
            if (edge && ss.rgb[3 * p] != one.rgb[3 * p]) partial++;
            if (!edge && one.coverage[p] != 0) {
                interior++;
                interior_same += std::fabs(ss.rgb[3 * p] - one.rgb[3 * p]) < 0.05f;
            }
        }
    CHECK(partial > 50);
    CHECK(interior_same > 0.95 * interior);
    isf_render_options bad = o;
    bad.samples = ISF_MAX_SAMPLES + 1;
    CHECK_THROWS(render(src, 8, 6, ISF_METHOD_REFERENCE, &bad));
}
