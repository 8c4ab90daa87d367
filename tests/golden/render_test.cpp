// The renderers: progressive against the ray caster on every example, refinement over snapshots,
// golden images, special views (nothing in view, the eye inside, the surface partly behind the eye),
// the two-thread model, cancellation and statistics.
#include "render_support.hpp"

#include "compiler/driver/image_io.hpp"

#include "isf/noise.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <thread>

using namespace isf;
using namespace isf::test;

namespace {

// Pixels where a and b differ in coverage, and those of them farther than `near` pixels from any
// pixel where b's coverage changes (its silhouettes); *only_b counts pixels that b covers and a not.
void coverage_diff(const Rendered& a, const Rendered& b, int near, long& diff, long& far_from_edge, long* only_b = nullptr) {
    diff = far_from_edge = 0;
    if (only_b) *only_b = 0;
    for (int j = 0; j < a.h; j++)
        for (int i = 0; i < a.w; i++) {
            size_t p = size_t(j) * a.w + i;
            if ((a.coverage[p] != 0) == (b.coverage[p] != 0)) continue;
            diff++;
            if (only_b && b.coverage[p] != 0) ++*only_b;
            bool edge = false;
            for (int dj = -near; dj <= near && !edge; dj++)
                for (int di = -near; di <= near && !edge; di++) {
                    int x = i + di, y = j + dj;
                    if (x < 0 || y < 0 || x >= a.w || y >= a.h) continue;
                    edge = (b.coverage[size_t(y) * a.w + x] != 0) != (b.coverage[p] != 0);
                }
            if (!edge) far_from_edge++;
        }
}

} // namespace

TEST_CASE("Progressive, ray-cast and reference renders agree on every example", "[golden][agreement]") {
    for (const std::string& f : example_files()) {
        std::string src = read_text(f);
        Rendered prog = render(src, 200, 150), ray = render(src, 200, 150, ISF_METHOD_RAYCAST),
                 ref = render(src, 200, 150, ISF_METHOD_REFERENCE);
        long pdiff, pfar, ref_only_p, rdiff, rfar, ref_only_r;
        coverage_diff(prog, ref, 2, pdiff, pfar, &ref_only_p);
        coverage_diff(ray, ref, 2, rdiff, rfar, &ref_only_r);
        long cov = covered(ref);
        // depth where both see the surface, in pixel footprints of the reference's depth
        double pu = std::sqrt(prog.cam.pu[0] * prog.cam.pu[0] + prog.cam.pu[1] * prog.cam.pu[1] + prog.cam.pu[2] * prog.cam.pu[2]);
        auto depth_close = [&](const Rendered& a, double within, long& both) {
            long close = 0;
            both = 0;
            for (size_t p = 0; p < a.coverage.size(); p++) {
                if (!(a.coverage[p] != 0 && ref.coverage[p] != 0)) continue;
                both++;
                if (std::fabs(a.depth[p] - ref.depth[p]) <= within * ref.depth[p] * pu) close++;
            }
            return close;
        };
        long pboth, rboth;
        long pclose = depth_close(prog, 0.01, pboth), rclose = depth_close(ray, 0.5, rboth);
        INFO(f << ": the reference covers " << cov << "; the progressive render differs at " << pdiff << " pixels ("
               << ref_only_p << " missed), its depth within 0.01 footprint at " << pclose << " of " << pboth
               << "; the ray caster differs at " << rdiff << " (" << ref_only_r << " missed, " << rfar
               << " more than 2 pixels from a silhouette), its depth within half a footprint at " << rclose << " of " << rboth);

        CHECK(prog.stats.done);
        CHECK(ray.stats.done);
        CHECK(ref.stats.done);
        CHECK(cov > 100);
        // The progressive renderer resolves a leaf with no sign change near it by the ray caster's test
        // along its pixel's ray, so its finished image covers what the ray caster's does: it never
        // misses a pixel, and differs from the reference at a few silhouette pixels (measured at
        // 200x150: at most 5, 0.11% of the covered pixels, as many as the ray caster); its depth is
        // a root of the same ray, within 0.01 of a footprint at 94% (ground) to 100% of the pixels
        // (a leaf's root is refined to 1/1000 of the leaf's depth; the ray may cross the surface
        // more than once inside a leaf where the detail is finer than a pixel).
        CHECK(ref_only_p == 0);
        CHECK(pfar == 0);
        CHECK(pdiff <= 0.002 * cov);
        CHECK(pclose >= 0.9 * pboth);
        // The ray caster accepts the first interval of 1/16 footprint that the rAA kernel cannot
        // exclude: it never misses a pixel, and dilates silhouettes where rays pass closer than its
        // ranges can tell (measured: at most 5 pixels of an example, all at silhouettes).
        CHECK(ref_only_r == 0);
        CHECK(rfar == 0);
        CHECK(rdiff <= 0.01 * cov);
        CHECK(rclose >= 0.95 * rboth);
        WARN(f << ": progressive depth within 0.01 footprint at " << pclose << " of " << pboth << "; ray caster extra "
               << rdiff << ", depth within half a footprint at " << rclose << " of " << rboth);
    }
}

TEST_CASE("A log-sum-exp blend against the reference: no false hit, nothing missed", "[golden][agreement][hull]") {
    // examples/lse_blend.isf: exponentials from e^-100 to e^100 over the bounds.  Before the hull its
    // ranges collapsed (a sum of exponentials whose range crossed zero, a log at log(DBL_MIN)) and in
    // bigger models of the kind every pixel "hit"; here every pixel must be the reference's.
    std::string src = read_text(source_path("examples/lse_blend.isf"));
    Rendered prog = render(src, 200, 150), ref = render(src, 200, 150, ISF_METHOD_REFERENCE);
    REQUIRE(prog.stats.done);
    long false_hits = 0, missed = 0;
    for (size_t p = 0; p < prog.coverage.size(); p++) {
        bool a = prog.coverage[p] != 0, b = ref.coverage[p] != 0;
        false_hits += a && !b;
        missed += b && !a;
    }
    INFO("the reference covers " << covered(ref) << " pixels; false hits " << false_hits << ", missed " << missed);
    CHECK(covered(ref) > 5000);
    CHECK(false_hits == 0);
    CHECK(missed == 0);
}

TEST_CASE("A sheet that f touches without crossing it: found at its depth, without a search per pixel",
          "[golden][agreement]") {
    // |plane|: f >= 0 everywhere, 0 on a tilted plane.  No probe of a leaf sees a sign change; the
    // ray caster's rule takes the first interval of 1/16 footprint it cannot exclude, in front of the
    // sheet by up to its rAA slack.  A leaf finds the sheet where the secants of its probes meet
    // (progressive.c, valley_of): exactly there, as f is linear on each side, with one rAA test
    // instead of a search.
    const char* src = "surface = abs(z - 0.3 * x - 0.2 * y - 0.5);\n"
                      "camera { eye = [0, 0, -4]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 40; }\n";
    Rendered prog = render(src, 64, 48), ray = render(src, 64, 48, ISF_METHOD_RAYCAST);
    double pu = std::sqrt(prog.cam.pu[0] * prog.cam.pu[0] + prog.cam.pu[1] * prog.cam.pu[1] + prog.cam.pu[2] * prog.cam.pu[2]);
    long both = 0, exact = 0, ray_exact = 0;
    double worst = 0;
    for (int j = 0; j < prog.h; j++)
        for (int i = 0; i < prog.w; i++) {
            size_t p = size_t(j) * size_t(prog.w) + size_t(i);
            REQUIRE(prog.coverage[p] == ray.coverage[p]); // (the same pixels: every one of them)
            if (prog.coverage[p] == 0) continue;
            // the plane's depth along the pixel's ray, o + t d (distance t |d|)
            double d[3], o[3];
            for (int k = 0; k < 3; k++) d[k] = (i + 0.5) * prog.cam.pu[k] + (j + 0.5) * prog.cam.pv[k] + prog.cam.pt[k], o[k] = prog.cam.o[k];
            double t = (0.5 - o[2] + 0.3 * o[0] + 0.2 * o[1]) / (d[2] - 0.3 * d[0] - 0.2 * d[1]);
            double dist = t * std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            double foot = dist * pu; // (a pixel footprint there)
            double e = std::fabs(prog.depth[p] - dist) / foot, er = std::fabs(ray.depth[p] - dist) / foot;
            both++;
            worst = std::max(worst, e);
            exact += e <= 1e-3;
            ray_exact += er <= 1e-3;
        }
    INFO(both << " pixels; within 1/1000 footprint: " << exact << " (the ray caster: " << ray_exact << "); worst "
              << worst << " footprints");
    CHECK(both == long(prog.w) * prog.h);
    CHECK(exact >= 0.9 * both); // (measured: 94 %; the ray caster 5 %)
    CHECK(worst <= 1.0 / 16);
    CHECK(ray_exact < 0.5 * both); // (the ray caster's rule: in front by its slack)
}

TEST_CASE("Snapshots refine: coverage error against the final image never grows", "[golden][progressive]") {
    for (const char* name : {"examples/sphere.isf", "examples/csg.isf", "examples/gyroid.isf"}) {
        SceneRenderer sr(read_text(source_path(name)), 200, 150);
        std::vector<Rendered> shots;
        uint64_t n = 100;
        while (true) {
            bool done = isf_renderer_step(sr.r, n, 0);
            shots.emplace_back();
            take(sr.r, shots.back());
            if (done) break;
            n *= 2;
        }
        const Rendered& fin = shots.back();
        REQUIRE(shots.size() >= 5);
        long prev = LONG_MAX;
        for (size_t k = 0; k < shots.size(); k++) {
            long diff, far;
            coverage_diff(shots[k], fin, 0, diff, far);
            INFO(name << ": snapshot " << k << " after " << shots[k].stats.iterations << " iterations differs at " << diff);
            CHECK(diff <= prev);
            prev = diff;
        }
        CHECK(prev == 0);
    }
}

TEST_CASE("Snapshots show the queued cells: the same image whenever they are rendered, over-covering the end",
          "[golden][progressive]") {
    // A queued cell is rendered when a snapshot first needs its pixels (docs/renderer.md, "The
    // refinement loop"): a snapshot after k iterations is the same image bit for bit whether the
    // render took snapshots before it or not, and every pixel the finished image covers is covered in
    // every snapshot (a cell that may hold the surface shows it in all its pixels).
    for (const char* name : {"examples/sphere.isf", "examples/csg.isf", "examples/gyroid.isf"}) {
        isf_render_options o;
        isf_render_options_default(&o);
        o.threads = 1;
        std::string src = read_text(source_path(name));
        SceneRenderer often(src, 160, 120, ISF_METHOD_PROGRESSIVE, &o);
        std::vector<Rendered> shots;
        bool done = false;
        while (!done) {
            done = isf_renderer_step(often.r, 300, 0);
            shots.emplace_back();
            take(often.r, shots.back());
        }
        REQUIRE(shots.size() >= 4);
        const Rendered& fin = shots.back();
        for (size_t k : {size_t(1), shots.size() / 2, shots.size() - 2}) {
            INFO(name << ": snapshot " << k << " of " << shots.size() << ", after " << shots[k].stats.iterations << " iterations");
            SceneRenderer once(src, 160, 120, ISF_METHOD_PROGRESSIVE, &o);
            // (the same steps: a batch of cells never spans two, so where steps end is part of the
            // order of the work)
            while (true) {
                isf_stats st;
                isf_renderer_stats(once.r, &st);
                if (st.iterations >= shots[k].stats.iterations) break;
                isf_renderer_step(once.r, 300, 0);
            }
            Rendered im;
            take(once.r, im);
            REQUIRE(im.stats.iterations == shots[k].stats.iterations);
            require_same_buffers(im, shots[k]);
            CHECK(im.stats.point_evals < shots[k].stats.point_evals); // (the earlier snapshots' shading)
        }
        for (size_t k = 0; k < shots.size(); k++) {
            long missing = 0;
            for (size_t p = 0; p < fin.coverage.size(); p++) missing += fin.coverage[p] > 0 && !(shots[k].coverage[p] > 0);
            INFO(name << ": snapshot " << k << " misses " << missing << " pixels of the finished image");
            CHECK(missing == 0);
        }
    }
}

TEST_CASE("Golden images: every example at 160x120 against the stored reference", "[golden][images]") {
    // Compared with a tolerance (never exact pixels): RMSE of the shaded image and the share of pixels
    // off by more than 0.1.  ISF_UPDATE_GOLDEN=1 rewrites the references (an explicit request only).
    bool update = std::getenv("ISF_UPDATE_GOLDEN") && std::string(std::getenv("ISF_UPDATE_GOLDEN")) == "1";
    for (const std::string& f : example_files()) {
        std::string name = std::filesystem::path(f).stem().string();
        std::string ref = source_path("tests/golden/images/" + name + ".png");
        Rendered im = render(read_text(f), 160, 120);
        std::vector<float> rgb(im.rgb.size());
        for (size_t i = 0; i < rgb.size(); i++) rgb[i] = std::min(1.0f, std::max(0.0f, im.rgb[i]));
        if (update) {
            std::filesystem::create_directories(std::filesystem::path(ref).parent_path());
            REQUIRE(write_image(ref, im.w, im.h, 3, rgb.data()) == "");
            WARN("rewrote " << ref);
            continue;
        }
        int w, h, ch;
        std::vector<float> want;
        INFO(f << " against " << ref);
        REQUIRE(read_image(ref, w, h, ch, want) == "");
        REQUIRE(w == im.w);
        REQUIRE(h == im.h);
        REQUIRE(ch == 3);
        double se = 0;
        long off = 0;
        for (size_t i = 0; i < rgb.size(); i++) {
            double d = rgb[i] - want[i];
            se += d * d;
            if (std::fabs(d) > 0.1) off++;
        }
        double rmse = std::sqrt(se / rgb.size());
        INFO("RMSE " << rmse << ", channels off by more than 0.1: " << off);
        CHECK(rmse <= 0.02);
        CHECK(off <= 0.01 * rgb.size());
    }
}

TEST_CASE("A scene with nothing in view gives the background", "[golden][views]") {
    // the sphere behind the camera, and beside it
    for (const char* cam : {"camera { eye = [0, 0, -4]; target = [0, 0, -8]; }", "camera { eye = [0, 0, -4]; target = [10, 0, -4]; fov = 20; }"}) {
        std::string src = std::string("surface = length(p) - 1;\nimage { background = [0.2, 0.3, 0.4]; }\n") + cam;
        for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST}) {
            Rendered im = render(src, 80, 60, method);
            INFO(cam << " method " << method);
            CHECK(im.stats.done);
            CHECK(covered(im) == 0);
            bool bg = true;
            for (size_t p = 0; p < im.coverage.size(); p++)
                bg &= im.rgb[3 * p] == 0.2f && im.rgb[3 * p + 1] == 0.3f && im.rgb[3 * p + 2] == 0.4f && std::isinf(im.depth[p]);
            CHECK(bg);
        }
    }
}

TEST_CASE("The eye inside the surface sees its inside everywhere", "[golden][views]") {
    // inside a sphere of radius 2, looking out: every pixel covered, at distance 2
    std::string src = "surface = length(p) - 2;\ncamera { eye = [0, 0, 0]; target = [0, 0, 1]; fov = 60; }\n";
    for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST}) {
        Rendered im = render(src, 80, 60, method);
        INFO("method " << method);
        CHECK(covered(im) == long(im.coverage.size()));
        double worst = 0;
        for (float d : im.depth) worst = std::max(worst, std::fabs(d - 2.0));
        CHECK(worst <= 0.02);
        // the inside is lit, not black: the normal is turned towards the eye
        double mean = 0;
        for (float c : im.rgb) mean += c;
        CHECK(mean / im.rgb.size() > 0.1);
    }
}

TEST_CASE("A surface partly behind the eye: only what lies in front is drawn", "[golden][views]") {
    // the eye just outside the unit sphere, a wide field of view: part of the sphere is behind
    std::string src = "surface = length(p) - 1;\ncamera { eye = [0.3, 0, -1.2]; target = [0.3, 0, 0]; fov = 150; }\n";
    Rendered im = render(src, 160, 120);
    Compare c = compare_with_sphere(im);
    INFO("exact hits " << c.exact_hits << ", missed " << c.missed << ", extra " << c.extra << ", dilation "
                       << c.max_dilation_px);
    CHECK(c.exact_hits > 1000);
    CHECK(c.missed == 0);
    CHECK(c.max_dilation_px <= 1.5);
    CHECK(c.p99_depth_err <= 0.05);
}

TEST_CASE("The two-thread model: a refiner thread and a display thread", "[golden][threads]") {
    SceneRenderer sr(read_text(source_path("examples/blend.isf")), 200, 150);
    struct Seen {
        std::atomic<int> frames{0};
        std::atomic<long> last_coverage_diff{-1};
        std::atomic<int> final_done{0};
        std::vector<float> coverage;
        bool monotone = true;
        long prev = -1;
    } seen;
    std::vector<float> rgb(3 * 200 * 150), cov(200 * 150);
    isf_image out{rgb.data(), nullptr, nullptr, nullptr, cov.data()};
    auto frame = [](void* user, const isf_image* img, const isf_stats* st) {
        Seen& s = *static_cast<Seen*>(user);
        // coverage only ever shrinks during refinement (a pixel once found empty stays empty); a frame
        // before the first step (the display may start first) shows no cell yet
        long n = 0;
        for (int p = 0; p < 200 * 150; p++) n += img->coverage[p] != 0;
        if (st->iterations > 0) {
            if (s.prev >= 0 && n > s.prev) s.monotone = false;
            s.prev = n;
        }
        s.frames++;
        if (st->done) s.final_done = 1;
    };
    isf_display* d = isf_display_start(sr.r, 200, &out, frame, &seen);
    REQUIRE(d);
    isf_refiner* t = isf_refiner_start(sr.r);
    REQUIRE(t);
    isf_refiner_join(t);
    isf_display_stop(d);
    CHECK(seen.frames >= 1);
    CHECK(seen.monotone);
    Rendered fin;
    take(sr.r, fin);
    CHECK(fin.stats.done);
    // the last frame shows the final image
    long diff = 0;
    for (size_t p = 0; p < cov.size(); p++) diff += (cov[p] != 0) != (fin.coverage[p] != 0);
    CHECK(diff == 0);
}

TEST_CASE("Cancelling a render from another thread stops it", "[golden][threads]") {
    // a render of a few seconds, in one unbounded step; another thread cancels it after 20 ms
    SceneRenderer sr(read_text(source_path("examples/gyroid.isf")), 800, 600);
    std::thread canceller([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        isf_renderer_cancel(sr.r);
    });
    int done = isf_renderer_step(sr.r, 0, 0);
    canceller.join();
    CHECK_FALSE(done);
    isf_stats st;
    isf_renderer_stats(sr.r, &st);
    CHECK(st.cancelled);
    CHECK_FALSE(st.done);
    // the snapshot still holds the best estimate so far
    Rendered im;
    take(sr.r, im);
    CHECK(covered(im) > 0);
}

TEST_CASE("Render statistics are consistent", "[golden][stats]") {
    isf_render_options o;
    isf_render_options_default(&o);
    o.variance_every = 1000;
    // one refiner: with several, a curve sample is the largest of their tops at that moment, which
    // depends on the schedule (the last one failed the fig. 5 check below once in CI, under load)
    o.threads = 1;
    SceneRenderer sr(read_text(source_path("examples/sphere.isf")), 200, 150, ISF_METHOD_PROGRESSIVE, &o);
    Rendered im = sr.finish();
    const isf_stats& s = im.stats;
    CHECK(s.done);
    CHECK(s.iterations == s.cells_pushed); // every queued cell was taken out
    CHECK(s.leaves > 0);
    CHECK(s.raa_evals >= s.iterations);
    CHECK(s.march_steps > 0);
    CHECK(s.peak_queue > 0);
    CHECK(s.peak_queue_bytes == s.peak_queue * s.cell_bytes);
    CHECK(s.cell_bytes == 40);
    CHECK(s.t_near > 0);
    CHECK(s.t_far > s.t_near);
    CHECK(s.queue_dropped == 0);
    size_t n;
    const float* curve = isf_renderer_variance_curve(sr.r, &n);
    REQUIRE(n == (s.iterations + 999) / 1000);
    // the top-of-queue variance falls by orders of magnitude (fig. 5)
    CHECK(curve[n - 1] < 0.01 * curve[0]);

    Rendered ray = render(read_text(source_path("examples/sphere.isf")), 200, 150, ISF_METHOD_RAYCAST);
    CHECK(ray.stats.iterations == 200 * 150); // rays
    CHECK(ray.stats.done);
}

TEST_CASE("Depth planes: from bounds, derived without them, or given", "[golden][planes]") {
    // with bounds: the depth range of the bounding sphere along the view
    Rendered a = render("surface = length(p) - 1;\nbounds sphere { center = [0, 0, 0]; radius = 1.5; }", 40, 30);
    CHECK(a.stats.t_near == Approx(4 - 1.5).epsilon(1e-6));
    CHECK(a.stats.t_far == Approx(4 + 1.5).epsilon(1e-6));
    // derived: brackets the sphere (depths 3 to 5 along the axis)
    Rendered b = render("surface = length(p) - 1;", 40, 30);
    CHECK(b.stats.t_near <= 3.0);
    CHECK(b.stats.t_near >= 1.5);
    CHECK(b.stats.t_far >= 4.0);
    CHECK(b.stats.t_far <= 8.0);
    // the same picture either way
    long diff, far;
    coverage_diff(a, b, 0, diff, far);
    CHECK(diff == 0);
}

TEST_CASE("Octave skipping leaves the planet's images unchanged", "[golden][noise]") {
    // The tolerance: coverage equal but for 0.5% of the covered pixels, shade RMSE at most 0.01
    // (measured at 160x120: orbit 0 pixels and 0.0003, ground 0 pixels and 0.0081, the speckle of
    // sub-pixel detail at the horizon).  From orbit most octaves are finer than the cells; on the
    // ground the cells near the eye need them all (measured: 92% and 41% of the octaves skipped).
    for (auto [name, saves] : {std::pair{"examples/planet/orbit.isf", 0.5}, std::pair{"examples/planet/ground.isf", 0.25}}) {
        std::string src = read_text(source_path(name));
        isf_noise_set_octave_skipping(1);
        Rendered skip = render(src, 160, 120);
        isf_noise_set_octave_skipping(0);
        Rendered all = render(src, 160, 120);
        isf_noise_set_octave_skipping(1);
        long diff, far;
        coverage_diff(skip, all, 0, diff, far);
        double se = 0;
        for (size_t i = 0; i < skip.rgb.size(); i++) se += (skip.rgb[i] - all.rgb[i]) * (skip.rgb[i] - all.rgb[i]);
        double rmse = std::sqrt(se / skip.rgb.size());
        INFO(name << ": octaves evaluated " << skip.stats.octaves_evaluated << " (skipped " << skip.stats.octaves_skipped
                  << ") against " << all.stats.octaves_evaluated << "; coverage differs at " << diff << " of "
                  << covered(all) << " pixels, RMSE " << rmse);
        CHECK(skip.stats.octaves_skipped > 0);
        CHECK(all.stats.octaves_skipped == 0);
        CHECK(skip.stats.octaves_evaluated < (1 - saves) * all.stats.octaves_evaluated);
        CHECK(diff <= 0.005 * covered(all));
        CHECK(rmse <= 0.01);
    }
}

TEST_CASE("The variance maps of figs. 7 and 8: defined on the surface, and showing the cellular creases", "[golden][noise]") {
    // Fig. 7 (sparse noise): the variance AOV is finite and positive on every covered pixel, 0 elsewhere.
    {
        Rendered im = render(read_text(source_path("examples/paper/fig7_sparse.isf")), 160, 120);
        long covered = 0, bad = 0;
        for (size_t i = 0; i < im.variance.size(); i++) {
            bool on = im.coverage[i] > 0;
            covered += on;
            bad += on ? !(std::isfinite(im.variance[i]) && im.variance[i] > 0) : im.variance[i] != 0;
        }
        CHECK(covered > 2000);
        CHECK(bad == 0);
    }
    // Fig. 8 (cellular noise F1): at a crease (where the nearest feature point changes, F2 - F1 ~ 0)
    // the ranges are wider, so the cells that wrote the pixels there have more variance.  The point of
    // each pixel is taken on its centre ray at its depth; its crease distance is F2 - F1 of 4 p.
    // (Measured at 160x120: 0.0250 at creases against 0.0181 away, 1.38 times; the variance also
    // grows with depth and at grazing angles, which both sets share.)  The paper's map: leaves of a
    // pixel.  A band leaf's pixels report the bound of its own, larger cell's form over their bracket,
    // whose nonlinear part is the cell's (docs/renderer.md, "Band leaves"): away from the creases,
    // where the band leaves are, 0.0215 instead of 0.0181.
    {
        isf_render_options paper;
        isf_render_options_default(&paper);
        paper.no_band_leaves = 1;
        Rendered im = render(read_text(source_path("examples/paper/fig8_cellular.isf")), 160, 120, ISF_METHOD_PROGRESSIVE, &paper);
        const isf_camera& c = im.cam;
        double near_sum = 0, far_sum = 0;
        long near_n = 0, far_n = 0;
        for (int j = 0; j < im.h; j++)
            for (int i = 0; i < im.w; i++) {
                size_t k = size_t(j) * im.w + i;
                if (!(im.coverage[k] >= 1) || !std::isfinite(im.depth[k])) continue;
                double d[3], len = 0;
                for (int a = 0; a < 3; a++) d[a] = (i + 0.5) * c.pu[a] + (j + 0.5) * c.pv[a] + c.pt[a], len += d[a] * d[a];
                len = std::sqrt(len);
                double q[3];
                for (int a = 0; a < 3; a++) q[a] = 4 * (c.o[a] + im.depth[k] * d[a] / len);
                double crease = isf_worley(q, ISF_WORLEY_F2F1, 0, nullptr);
                if (crease < 0.03) near_sum += im.variance[k], near_n++;
                if (crease > 0.3) far_sum += im.variance[k], far_n++;
            }
        REQUIRE(near_n > 50);
        REQUIRE(far_n > 50);
        double near_mean = near_sum / near_n, far_mean = far_sum / far_n;
        INFO("mean variance at creases " << near_mean << " (" << near_n << " pixels), away " << far_mean << " (" << far_n << ")");
        CHECK(near_mean > 1.2 * far_mean);
    }
}
