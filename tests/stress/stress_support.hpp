// Shared by the numerical stress tests (tests/stress, docs/robustness.md): a render that stops with a
// clear failure instead of running on, checks that no NaN reaches an image buffer, the coverage of a
// render against the reference's (a surface silently dropped shows as a pixel the reference covers
// and the render does not), and the soundness of the rAA kernel over cells of a view, checked by dense
// point sampling with the point kernel.
#pragma once
#include "render_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>

namespace isf::test {

// Every pixel of a stress image is 1x1 to a few thousand; the renderer's memory is 4 bytes a pixel,
// 32 bytes a record, 32 bytes a queued cell (at most 8 a pixel + 4096).  Records that no pixel shows
// are dropped once there are 2 a pixel (at least 131072; docs/renderer.md), so they take at most
// that, plus what one iteration adds, rounded up to whole chunks of 65536 (2 MiB).  The bound the
// stress tests hold every render to: the queue at its cap, the records at theirs plus two chunks,
// plus 8 MiB.
inline uint64_t memory_bound(const Rendered& im, uint64_t records_per_pixel = 2) {
    uint64_t npix = uint64_t(im.w) * im.h;
    uint64_t records = std::max<uint64_t>(records_per_pixel * npix, 131072) + 2 * 65536;
    return 4 * npix + 32 * (8 * npix + 4096) + 32 * records + (8u << 20);
}

// Steps the renderer to completion in bounded pieces; fails (rather than running on) once it has
// taken more than max_iterations iterations or max_raa rAA evaluations.
inline Rendered finish_bounded(SceneRenderer& sr, uint64_t max_iterations, uint64_t max_raa = UINT64_MAX) {
    isf_stats s{};
    while (!isf_renderer_step(sr.r, 4096, 0)) {
        isf_renderer_stats(sr.r, &s);
        if (s.iterations > max_iterations || s.raa_evals > max_raa) {
            FAIL("the render did not finish within its bound: " << s.iterations << " iterations (bound "
                                                               << max_iterations << "), " << s.raa_evals
                                                               << " rAA evaluations (bound " << max_raa << ")");
        }
    }
    Rendered out;
    take(sr.r, out);
    return out;
}

// The first problem in the image buffers ("" when there is none): a NaN or infinity in rgb, normal or
// variance, a NaN depth, a covered pixel without a finite depth or an uncovered one with a finite
// depth, a coverage other than 0 or 1, a normal neither unit nor zero.
inline std::string buffer_problem(const Rendered& im) {
    char buf[256];
    size_t n = size_t(im.w) * im.h;
    for (size_t p = 0; p < n; p++) {
        int i = int(p % im.w), j = int(p / im.w);
        for (int c = 0; c < 3; c++)
            if (!std::isfinite(im.rgb[3 * p + c]) || im.rgb[3 * p + c] < 0) {
                std::snprintf(buf, sizeof buf, "rgb[%d] of pixel (%d, %d) is %g", c, i, j, im.rgb[3 * p + c]);
                return buf;
            }
        float nl = 0;
        for (int c = 0; c < 3; c++) {
            if (!std::isfinite(im.normal[3 * p + c])) {
                std::snprintf(buf, sizeof buf, "normal[%d] of pixel (%d, %d) is %g", c, i, j, im.normal[3 * p + c]);
                return buf;
            }
            nl += im.normal[3 * p + c] * im.normal[3 * p + c];
        }
        if (nl != 0 && std::fabs(nl - 1) > 1e-4) {
            std::snprintf(buf, sizeof buf, "the normal of pixel (%d, %d) has length %g", i, j, std::sqrt(nl));
            return buf;
        }
        if (!std::isfinite(im.variance[p]) || im.variance[p] < 0) {
            std::snprintf(buf, sizeof buf, "the variance of pixel (%d, %d) is %g", i, j, im.variance[p]);
            return buf;
        }
        float cov = im.coverage[p], d = im.depth[p];
        if (cov != 0 && cov != 1) {
            std::snprintf(buf, sizeof buf, "the coverage of pixel (%d, %d) is %g", i, j, cov);
            return buf;
        }
        if (std::isnan(d) || (cov == 1 && !(std::isfinite(d) && d >= 0)) || (cov == 0 && d != INFINITY)) {
            std::snprintf(buf, sizeof buf, "the depth of pixel (%d, %d) is %g (coverage %g)", i, j, d, cov);
            return buf;
        }
    }
    return "";
}

// Pixels the reference covers and the render does not (a dropped surface), and the other way round.
struct CoverDiff {
    long ref = 0, test = 0, dropped = 0, extra = 0;
};
inline CoverDiff cover_diff(const Rendered& test, const Rendered& ref) {
    CoverDiff d;
    REQUIRE(test.w == ref.w);
    REQUIRE(test.h == ref.h);
    for (size_t p = 0; p < ref.coverage.size(); p++) {
        bool a = test.coverage[p] != 0, b = ref.coverage[p] != 0;
        d.ref += b, d.test += a, d.dropped += b && !a, d.extra += a && !b;
    }
    return d;
}

// The rAA kernel against the point kernel over cells of a view: every value of the point kernel at a
// point sampled in a cell (its corners, and random points) must lie in the kernel's range over the cell.
struct Soundness {
    long cells = 0, points = 0, outside = 0, nan_points = 0, top = 0;
    double worst = 0;  // the largest distance of a value outside its range, relative to the range's radius
    std::string first; // the first value outside its range
};

// cells: half of them random nodes of the renderer's cell tree (image-plane blocks of 2^-a of the image,
// t-tree nodes of level 0 to 52), half around the reference's first hit along a random pixel's ray
// (the cells that decide whether a surface is dropped), at every scale from the whole depth range down
// to 2^-30 of the depth.
// raa: a kernel to check instead of the compiled one (the test that the check can fail).
inline Soundness sample_cells(const std::string& source, int w, int h, int ncells, int npoints, uint64_t seed = 1,
                              const isf_view* view = nullptr, isf_raa_fn raa = nullptr) {
    SceneRenderer ref(source, w, h, ISF_METHOD_REFERENCE, nullptr, view);
    const isf_camera cam = *isf_renderer_camera(ref.r);
    isf_stats st;
    isf_renderer_stats(ref.r, &st);
    double t_near = st.t_near, t_far = st.t_far;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U01(0, 1);
    Soundness s;
    for (int c = 0; c < ncells; c++) {
        double ua, ub, va, vb, ta, tb;
        bool near_hit = false;
        if (c % 2 == 1) {
            // around the first hit of a random pixel's ray
            int i = int(U01(rng) * w), j = int(U01(rng) * h);
            double dist;
            if (isf_renderer_pick(ref.r, i + 0.5, j + 0.5, &dist, nullptr)) {
                double d[3];
                for (int k = 0; k < 3; k++) d[k] = (i + 0.5) * cam.pu[k] + (j + 0.5) * cam.pv[k] + cam.pt[k];
                double t = dist / std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                double half = std::ldexp(t_far - t_near, -int(U01(rng) * 31)) * (0.25 + U01(rng));
                double off = (U01(rng) - 0.5) * half;
                ta = std::max(t_near, t - half + off), tb = std::min(t_far, t + half + off);
                double px = std::ldexp(1.0, -int(U01(rng) * 8)) * (U01(rng) * 4);
                ua = i + 0.5 - px * U01(rng), ub = i + 0.5 + px * U01(rng);
                va = j + 0.5 - px * U01(rng), vb = j + 0.5 + px * U01(rng);
                near_hit = tb > ta;
            }
        }
        if (!near_hit) {
            int a = int(U01(rng) * 12), b = int(U01(rng) * 12);
            double uw = std::ldexp(double(w), -a), vh = std::ldexp(double(h), -b);
            ua = std::floor(U01(rng) * std::ldexp(1.0, a)) * uw, ub = ua + uw;
            va = std::floor(U01(rng) * std::ldexp(1.0, b)) * vh, vb = va + vh;
            int L = int(U01(rng) * 53);
            double hh = std::ldexp(t_far - t_near, -L);
            double idx = std::floor(U01(rng) * std::ldexp(1.0, L));
            ta = t_near + idx * hh, tb = std::min(t_far, t_near + (idx + 1) * hh);
            if (!(tb > ta)) continue;
        }
        isf_raa xyz[3], f;
        isf_cell_coords(&cam, ua, ub, va, vb, ta, tb, xyz);
        (raa ? raa : ref.k.raa)(xyz, ref.params.data(), &f);
        double lo, hi;
        isf_raa_range(&f, &lo, &hi);
        bool top = !(lo > -INFINITY) && !(hi < INFINITY);
        s.cells++;
        s.top += top;
        for (int q = 0; q < npoints; q++) {
            double u, v, t;
            if (q < 8) {
                u = (q & 1) ? ub : ua, v = (q & 2) ? vb : va, t = (q & 4) ? tb : ta;
            } else {
                u = ua + U01(rng) * (ub - ua), v = va + U01(rng) * (vb - va), t = ta + U01(rng) * (tb - ta);
            }
            double x[3], out[4];
            for (int k = 0; k < 3; k++) x[k] = cam.o[k] + t * (u * cam.pu[k] + v * cam.pv[k] + cam.pt[k]);
            ref.k.point(x, ref.params.data(), out);
            s.points++;
            double val = out[0];
            if (std::isnan(val)) {
                s.nan_points++;
                continue;
            }
            if (val >= lo && val <= hi) continue;
            s.outside++;
            double rad = 0.5 * (hi - lo);
            double excess = (val < lo ? lo - val : val - hi) / (rad > 0 ? rad : 1);
            if (!(excess <= s.worst)) s.worst = excess;
            if (s.first.empty()) {
                char buf[512];
                std::snprintf(buf, sizeof buf,
                              "f(%.17g, %.17g, %.17g) = %.17g outside [%.17g, %.17g] (cell u [%g, %g] v [%g, %g] "
                              "t [%.17g, %.17g])",
                              x[0], x[1], x[2], val, lo, hi, ua, ub, va, vb, ta, tb);
                s.first = buf;
            }
        }
    }
    return s;
}

// A one-line summary of a render, for the test's log (and docs/robustness.md).
inline std::string summary(const Rendered& im) {
    const isf_stats& s = im.stats;
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "%dx%d: %" PRIu64 " iterations, %" PRIu64 " leaves, max level %u (t %u), %" PRIu64
                  " rAA, %" PRIu64 " marches cut, peak queue %" PRIu64 ", memory %.2f MiB, %" PRIu64 " records, covered %ld, t [%g, %g], %.3f s",
                  im.w, im.h, s.iterations, s.leaves, s.max_level, s.max_t_level, s.raa_evals, s.marches_cut, s.peak_queue,
                  s.memory_bytes / 1048576.0, s.records, covered(im), s.t_near, s.t_far, s.seconds);
    return buf;
}

// One stress case: the progressive render (bounded), the reference's and optionally the ray caster's,
// and the rAA kernel sampled over cells of the view.  Checks, for each render: it finishes within its
// bound, no NaN in any buffer, memory under memory_bound; against the reference: no pixel it covers is
// left uncovered (no surface dropped); over the sampled cells: no point value outside its range.
struct CaseOptions {
    uint64_t max_iterations = 4000000; // progressive; the ray caster and the reference: pixels
    uint64_t max_raa = UINT64_MAX;
    bool reference = true, raycast = false;
    int cells = 300, points = 48;       // soundness sampling (0 cells: none)
    const isf_view* view = nullptr;
    const isf_render_options* options = nullptr; // progressive
    uint64_t records_per_pixel = 2; // the records' cap (isf_render_options.max_records, by default)
    // The reference may report hits where there is no root: its tangent rule accepts a segment of 2^-40
    // of the depth that the ranges cannot exclude, without a sign change; where rounding is coarser
    // than the ranges can resolve (a staircase of f), such "hits" are false.  Then only the dropped
    // pixels where the reference's hit is a sign change of f count.
    bool reference_false_hits = false;
};
struct CaseResult {
    Rendered prog, ref, ray;
    CoverDiff d, d_ray;
    long dropped_roots = 0; // dropped pixels where the reference's hit is a sign change of f
    Soundness snd;
};

inline void check_render(const char* what, const Rendered& im, uint64_t records_per_pixel) {
    INFO(what << ": " << summary(im));
    CHECK(im.stats.done == 1);
    CHECK(buffer_problem(im) == "");
    CHECK(im.stats.memory_bytes <= memory_bound(im, records_per_pixel));
    CHECK(im.stats.memory_bytes >= 4u * uint64_t(im.w) * im.h); // the counter counts
}

inline CaseResult stress_case(const char* name, const std::string& src, int w, int h, const CaseOptions& o = {}) {
    CaseResult r;
    {
        SceneRenderer sr(src, w, h, ISF_METHOD_PROGRESSIVE, o.options, o.view);
        r.prog = finish_bounded(sr, o.max_iterations, o.max_raa);
    }
    std::printf("[%s] progressive %s\n", name, summary(r.prog).c_str());
    check_render("progressive", r.prog, o.records_per_pixel);
    if (o.reference) {
        SceneRenderer sr(src, w, h, ISF_METHOD_REFERENCE, nullptr, o.view);
        r.ref = finish_bounded(sr, uint64_t(w) * h, o.max_raa);
        r.d = cover_diff(r.prog, r.ref);
        std::printf("[%s] reference   %s\n", name, summary(r.ref).c_str());
        std::printf("[%s] coverage: reference %ld, progressive %ld, dropped %ld, extra %ld\n", name, r.d.ref, r.d.test,
                    r.d.dropped, r.d.extra);
        check_render("reference", r.ref, o.records_per_pixel);
        const isf_camera& cam = r.ref.cam;
        for (size_t p = 0; p < r.ref.coverage.size(); p++) {
            if (!(r.ref.coverage[p] != 0 && r.prog.coverage[p] == 0)) continue;
            double u = int(p % w) + 0.5, v = int(p / w) + 0.5, dist, d[3];
            if (!isf_renderer_pick(sr.r, u, v, &dist, nullptr)) continue;
            for (int k = 0; k < 3; k++) d[k] = u * cam.pu[k] + v * cam.pv[k] + cam.pt[k];
            double t = dist / std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            auto f = [&](double tt) {
                double x[3];
                for (int k = 0; k < 3; k++) x[k] = cam.o[k] + tt * d[k];
                return sr.k.value(x, sr.params.data());
            };
            double fa = f(t * (1 - 0x1p-30)), fb = f(t * (1 + 0x1p-30));
            if (f(t) == 0 || (fa < 0) != (fb < 0)) r.dropped_roots++;
        }
        if (r.d.dropped)
            std::printf("[%s] dropped pixels whose reference hit is a sign change of f: %ld\n", name, r.dropped_roots);
        CHECK(r.dropped_roots == 0);
        INFO("progressive against the reference: " << r.d.ref << " covered by the reference, " << r.d.test
                                                   << " by the progressive, " << r.d.extra << " extra");
        if (!o.reference_false_hits) CHECK(r.d.dropped == 0);
    }
    if (o.raycast) {
        SceneRenderer sr(src, w, h, ISF_METHOD_RAYCAST, nullptr, o.view);
        r.ray = finish_bounded(sr, uint64_t(w) * h, o.max_raa);
        std::printf("[%s] raycast     %s\n", name, summary(r.ray).c_str());
        check_render("raycast", r.ray, o.records_per_pixel);
        if (o.reference) {
            r.d_ray = cover_diff(r.ray, r.ref);
            std::printf("[%s] raycast coverage: dropped %ld, extra %ld\n", name, r.d_ray.dropped, r.d_ray.extra);
            CHECK(r.d_ray.dropped == 0);
        }
    }
    if (o.cells > 0) {
        r.snd = sample_cells(src, w, h, o.cells, o.points, 1, o.view);
        std::printf("[%s] soundness: %ld cells (%ld top), %ld points, %ld outside (worst %g radii), %ld NaN\n", name,
                    r.snd.cells, r.snd.top, r.snd.points, r.snd.outside, r.snd.worst, r.snd.nan_points);
        INFO(r.snd.first);
        CHECK(r.snd.outside == 0);
    }
    std::fflush(stdout);
    return r;
}

} // namespace isf::test
