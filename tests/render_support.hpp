// Shared by the renderer tests: render a compiled scene in memory, and the exact sphere.
#pragma once
#include "support.hpp"

#include <catch2/catch.hpp>

#include "compiler/scene_render.hpp"
#include "isf/render.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

namespace isf::test {

struct Rendered {
    int w = 0, h = 0;
    std::vector<float> rgb, depth, normal, variance, coverage;
    isf_stats stats{};
    isf_camera cam{};
};

inline void take(isf_renderer* r, Rendered& out) {
    const isf_camera* cam = isf_renderer_camera(r);
    out.cam = *cam;
    out.w = cam->width, out.h = cam->height;
    size_t n = size_t(out.w) * out.h;
    out.rgb.assign(3 * n, 0), out.depth.assign(n, 0), out.normal.assign(3 * n, 0), out.variance.assign(n, 0),
        out.coverage.assign(n, 0);
    isf_image img{out.rgb.data(), out.depth.data(), out.normal.data(), out.variance.data(), out.coverage.data()};
    isf_renderer_snapshot(r, &img);
    isf_renderer_stats(r, &out.stats);
}

// Every example's path, sorted.
inline std::vector<std::string> example_files() {
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("examples")))
        if (e.path().extension() == ".isf") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

// The pixels a render covers.
inline long covered(const Rendered& r) {
    long n = 0;
    for (float c : r.coverage) n += c != 0;
    return n;
}

// Every buffer of two renders, bit for bit (sizes first).
inline bool same_floats(const std::vector<float>& x, const std::vector<float>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * sizeof(float)) == 0;
}
inline void require_same_buffers(const Rendered& a, const Rendered& b) {
    REQUIRE(a.w == b.w);
    REQUIRE(a.h == b.h);
    CHECK(same_floats(a.coverage, b.coverage));
    CHECK(same_floats(a.rgb, b.rgb));
    CHECK(same_floats(a.depth, b.depth));
    CHECK(same_floats(a.normal, b.normal));
    CHECK(same_floats(a.variance, b.variance));
}
// The same cells, tested and shaded the same way: the kernel evaluations and the iterations.
inline void require_same_evaluations(const Rendered& a, const Rendered& b) {
    CHECK(a.stats.iterations == b.stats.iterations);
    CHECK(a.stats.raa_evals == b.stats.raa_evals);
    CHECK(a.stats.point_evals == b.stats.point_evals);
    CHECK(a.stats.value_evals == b.stats.value_evals);
}

// The same tests of cells and rays, whatever was shaded: all of require_same_work but the point
// evaluations and records (a snapshot makes its own: it renders the queued cells it is the first to show).
// (live_nodes is not compared here: it differs where a specialisation table or t-ancestry fills up, which
// depends on the order of the work; threads_test checks it where they do not.)
inline void require_same_tests(const Rendered& a, const Rendered& b) {
    require_same_buffers(a, b);
    CHECK(a.stats.iterations == b.stats.iterations);
    CHECK(a.stats.raa_evals == b.stats.raa_evals);
    CHECK(a.stats.value_evals == b.stats.value_evals);
    CHECK(a.stats.cells_pushed == b.stats.cells_pushed);
    CHECK(a.stats.cells_discarded == b.stats.cells_discarded);
    CHECK(a.stats.leaves == b.stats.leaves);
    CHECK(a.stats.march_steps == b.stats.march_steps);
    CHECK(a.stats.queue_dropped == 0);
    CHECK(b.stats.queue_dropped == 0);
}
// The same work: the same buffers and evaluations, and cells pushed, discarded, marched and records made
// the same way (the queues never full).
inline void require_same_work(const Rendered& a, const Rendered& b) {
    require_same_tests(a, b);
    CHECK(a.stats.point_evals == b.stats.point_evals);
    CHECK(a.stats.records == b.stats.records);
}

// A renderer for a compiled scene (the caller destroys it); view, method and options may be overridden.
struct SceneRenderer {
    std::unique_ptr<FrontendResult> fr;
    Kernels k;
    std::vector<double> params;
    isf_renderer* r = nullptr;

    SceneRenderer(const std::string& source, int w, int h, int method = ISF_METHOD_PROGRESSIVE,
                  const isf_render_options* opt = nullptr, const isf_view* view = nullptr,
                  const JitOptions& jo = {}) {
        fr = compile_ok(source);
        k = kernels(fr->graph, Jit::Cpu::Host, jo);
        params = default_params(fr->graph);
        isf_view v = view ? *view : view_of(fr->scene, w, h);
        isf_shading s = shading_of(fr->scene);
        isf_bounds b = bounds_of(fr->scene);
        isf_render_options o;
        if (opt) o = *opt;
        else isf_render_options_default(&o);
        o.method = method;
        isf_kernels surf = kernels_c(k, params);
        char err[256];
        r = isf_renderer_create(&v, &s, &b, &surf, &o, err, sizeof err);
        if (!r) throw std::runtime_error(std::string("cannot create a renderer: ") + err);
    }
    ~SceneRenderer() {
        isf_renderer_destroy(r);
        jit().release(k.handle);
    }
    Rendered finish() {
        while (!isf_renderer_step(r, 0, 0)) {
        }
        Rendered out;
        take(r, out);
        return out;
    }
    // Steps of `every` iterations with a snapshot after each, as a preview takes them (a snapshot
    // renders the queued cells not shown yet: it writes records), to the end.
    Rendered finish_previewed(uint64_t every) {
        Rendered out;
        while (!isf_renderer_step(r, every, 0)) take(r, out);
        take(r, out);
        return out;
    }
};

inline Rendered render(const std::string& source, int w, int h, int method = ISF_METHOD_PROGRESSIVE,
                       const isf_render_options* opt = nullptr, const isf_view* view = nullptr,
                       const JitOptions& jo = {}) {
    SceneRenderer sr(source, w, h, method, opt, view, jo);
    return sr.finish();
}

// The ray through the centre of pixel (i, j) and its hit with the sphere |x - c| = R: the distance
// along the unit ray, or -1; *miss_px is how far (in pixels, roughly) the ray passes outside it.
inline double sphere_hit(const isf_camera& cam, int i, int j, const double c[3], double R, double* miss_px = nullptr) {
    double d[3], o[3];
    for (int k = 0; k < 3; k++) d[k] = (i + 0.5) * cam.pu[k] + (j + 0.5) * cam.pv[k] + cam.pt[k], o[k] = cam.o[k] - c[k];
    double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double& x : d) x /= dl;
    double b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    double cc = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - R * R;
    double disc = b * b - cc;
    if (miss_px) {
        // distance from the centre to the ray, minus R, in pixel footprints at the closest point
        double closest = std::sqrt(std::max(0.0, (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]) - b * b));
        double t = -b;
        double pix = std::sqrt(cam.pu[0] * cam.pu[0] + cam.pu[1] * cam.pu[1] + cam.pu[2] * cam.pu[2]) * std::max(t, 1e-9);
        *miss_px = (closest - R) / pix;
    }
    if (disc < 0) return -1;
    double s = std::sqrt(disc);
    double t = -b - s;
    if (t < 0) t = -b + s;
    return t >= 0 ? t : -1;
}

// The renderer against an exact sphere: coverage (missed and extra pixels, how far outside the
// silhouette the extra ones are) and depth error in pixel footprints.
struct Compare {
    long exact_hits = 0, missed = 0, extra = 0;
    double max_dilation_px = 0; // how far outside the silhouette an extra pixel's ray passes
    double max_depth_err = 0, mean_depth_err = 0, p99_depth_err = 0; // in pixel footprints at that depth
    double max_depth_err_facing = 0; // where the ray meets the surface at more than 10 degrees
    long depth_n = 0;
};

inline Compare compare_with_sphere(const Rendered& im, const double centre[3] = nullptr, double R = 1.0) {
    static const double origin[3] = {0, 0, 0};
    if (!centre) centre = origin;
    Compare c;
    std::vector<double> errs;
    double pu = std::sqrt(im.cam.pu[0] * im.cam.pu[0] + im.cam.pu[1] * im.cam.pu[1] + im.cam.pu[2] * im.cam.pu[2]);
    for (int j = 0; j < im.h; j++)
        for (int i = 0; i < im.w; i++) {
            size_t p = size_t(j) * im.w + i;
            double miss;
            double t = sphere_hit(im.cam, i, j, centre, R, &miss);
            bool hit = t >= 0, cov = im.coverage[p] != 0;
            if (hit) c.exact_hits++;
            if (hit && !cov) c.missed++;
            if (!hit && cov) {
                c.extra++;
                c.max_dilation_px = std::max(c.max_dilation_px, miss);
            }
            if (hit && cov) {
                // the footprint at the hit: its distance along the ray, times a pixel at depth 1
                double err = std::fabs(im.depth[p] - t) / (t * pu);
                c.max_depth_err = std::max(c.max_depth_err, err);
                c.mean_depth_err += err;
                errs.push_back(err);
                // the angle between the ray and the surface: sin = |n . d| at the hit
                double d[3], x[3];
                for (int k = 0; k < 3; k++) d[k] = (i + 0.5) * im.cam.pu[k] + (j + 0.5) * im.cam.pv[k] + im.cam.pt[k];
                double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                for (int k = 0; k < 3; k++) x[k] = im.cam.o[k] + t * d[k] / dl;
                double s = std::fabs((x[0] - centre[0]) * d[0] + (x[1] - centre[1]) * d[1] + (x[2] - centre[2]) * d[2]) / (dl * R);
                if (s > std::sin(10 * M_PI / 180)) c.max_depth_err_facing = std::max(c.max_depth_err_facing, err);
                c.depth_n++;
            }
        }
    if (c.depth_n) c.mean_depth_err /= c.depth_n;
    if (!errs.empty()) {
        std::sort(errs.begin(), errs.end());
        c.p99_depth_err = errs[size_t(0.99 * (errs.size() - 1))];
    }
    return c;
}


} // namespace isf::test
