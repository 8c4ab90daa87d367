// Threads (docs/renderer.md "Threads"): the finished image is bit for bit the same for any number of
// refiners, on every example and with every method; a step's budget holds across them; snapshots taken
// while they run, and after a cancel, are consistent.  (make test-tsan runs these under ThreadSanitizer.)
#include "render_support.hpp"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>

using namespace isf;
using namespace isf::test;

namespace {

isf_render_options with_threads(int n, int method = ISF_METHOD_PROGRESSIVE, bool prune = true) {
    isf_render_options o;
    isf_render_options_default(&o);
    o.threads = n;
    o.method = method;
    o.no_prune = !prune;
    return o;
}

// Every pixel shows a record that a refiner finished: the background, or a shaded point in front of
// the eye with a unit normal (or none) and finite colours.
void require_consistent(const Rendered& im) {
    size_t n = size_t(im.w) * im.h, bad = 0;
    for (size_t p = 0; p < n; p++) {
        bool ok = true;
        for (int c = 0; c < 3; c++) ok = ok && std::isfinite(im.rgb[3 * p + c]);
        if (im.coverage[p] == 0) {
            ok = ok && im.depth[p] == INFINITY && im.variance[p] == 0;
        } else {
            double nn = 0;
            for (int c = 0; c < 3; c++) nn += double(im.normal[3 * p + c]) * im.normal[3 * p + c];
            ok = ok && im.coverage[p] == 1 && im.depth[p] > 0 && std::isfinite(im.depth[p]) && im.variance[p] >= 0 &&
                 (nn == 0 || std::fabs(nn - 1) < 1e-4);
        }
        if (!ok) bad++;
    }
    CHECK(bad == 0);
}

} // namespace

TEST_CASE("threads: every example renders the same image with 1, 2 and 7 threads", "[golden][threads]") {
    int n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (e.path().extension() != ".isf") continue;
        std::string src = read_text(e.path().string());
        INFO(e.path().string());
        isf_render_options o1 = with_threads(1), o2 = with_threads(2), o7 = with_threads(7);
        Rendered a = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &o1);
        Rendered b = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &o2);
        Rendered c = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &o7);
        CHECK(a.stats.threads == 1);
        CHECK(b.stats.threads == 2);
        CHECK(c.stats.threads == 7);
        CHECK(a.stats.steals == 0);
        require_same_work(a, b);
        require_same_work(a, c);
        n++;
    }
    CHECK(n >= 10);
}

TEST_CASE("threads: the refiners share the work of a large render, to the same image", "[golden][threads]") {
    std::string src = read_text(source_path("examples/csg.isf"));
    for (bool prune : {true, false}) {
        INFO("prune " << prune);
        isf_render_options o1 = with_threads(1, ISF_METHOD_PROGRESSIVE, prune),
                           o4 = with_threads(4, ISF_METHOD_PROGRESSIVE, prune);
        Rendered a = render(src, 320, 240, ISF_METHOD_PROGRESSIVE, &o1);
        Rendered b = render(src, 320, 240, ISF_METHOD_PROGRESSIVE, &o4);
        require_same_work(a, b);
        // the others started with empty queues: all they refined, they took from refiner 0's
        CHECK(b.stats.steals > 0);
        CHECK(b.stats.cells_stolen >= b.stats.steals);
        // a taken cell keeps its specialisations and its t-ancestry (made again in the thief's
        // tables), so every test computes the nodes it computes on one thread (a cell that dropped
        // its t-ancestry would march and test its rays under its column's specialisation)
        if (prune) CHECK(a.stats.live_nodes == b.stats.live_nodes);
    }
}

TEST_CASE("threads: the ray caster and the reference give the same image on any number of threads", "[golden][threads]") {
    for (const char* f : {"examples/csg.isf", "examples/sphere.isf"}) {
        std::string src = read_text(source_path(f));
        for (int method : {ISF_METHOD_RAYCAST, ISF_METHOD_REFERENCE}) {
            INFO(f << " method " << method);
            isf_render_options o1 = with_threads(1, method), o3 = with_threads(3, method);
            o1.samples = o3.samples = method == ISF_METHOD_REFERENCE ? 2 : 1;
            Rendered a = render(src, 64, 48, method, &o1);
            Rendered b = render(src, 64, 48, method, &o3);
            require_same_work(a, b);
        }
    }
}

TEST_CASE("threads: a step's iteration budget holds across threads, and each step ends consistent", "[golden][threads]") {
    std::string src = read_text(source_path("examples/blend.isf"));
    for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST}) {
        INFO("method " << method);
        isf_render_options o = with_threads(3, method);
        SceneRenderer sr(src, 120, 90, method, &o);
        uint64_t total = 0;
        int steps = 0;
        bool done = false;
        while (!done) {
            done = isf_renderer_step(sr.r, 250, 0);
            Rendered im;
            take(sr.r, im);
            if (!done) {
                total += 250;
                REQUIRE(im.stats.iterations == total); // never more than the budget, and all of it
            }
            require_consistent(im);
            steps++;
        }
        CHECK(steps > 3);
        Rendered last;
        take(sr.r, last);
        isf_render_options o1 = with_threads(1, method);
        Rendered one = render(src, 120, 90, method, &o1);
        // the same work but for the snapshots' own: each rendered the queued cells it was the
        // first to show (a point evaluation and a record each), which one, without snapshots, never did
        require_same_tests(one, last);
        CHECK(last.stats.point_evals - one.stats.point_evals == last.stats.records - one.stats.records);
        if (method == ISF_METHOD_PROGRESSIVE) CHECK(last.stats.point_evals > one.stats.point_evals);
        else CHECK(last.stats.point_evals == one.stats.point_evals);
    }
}

TEST_CASE("threads: snapshots while several threads refine, and after a cancel, are consistent", "[golden][threads]") {
    std::string src = read_text(source_path("examples/gyroid.isf"));
    isf_render_options o = with_threads(4);
    SceneRenderer sr(src, 400, 300, ISF_METHOD_PROGRESSIVE, &o);
    isf_refiner* t = isf_refiner_start(sr.r);
    REQUIRE(t);
    for (int i = 0; i < 6; i++) {
        Rendered im;
        take(sr.r, im); // waits for the step between two
        require_consistent(im);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    isf_renderer_cancel(sr.r);
    isf_refiner_join(t);
    Rendered after;
    take(sr.r, after);
    require_consistent(after);
    if (!after.stats.done) CHECK(after.stats.cancelled == 1);
    CHECK(after.stats.threads == 4);
}

TEST_CASE("threads: invalid counts are refused", "[golden][threads]") {
    auto fr = compile_ok(read_text(source_path("examples/sphere.isf")));
    Kernels k = kernels(fr->graph);
    std::vector<double> params = default_params(fr->graph);
    isf_view v = view_of(fr->scene, 32, 24);
    isf_shading sh = shading_of(fr->scene);
    isf_bounds b = bounds_of(fr->scene);
    isf_kernels surf = kernels_c(k, params);
    for (int n : {-1, 65, 1000}) {
        INFO(n);
        isf_render_options o = with_threads(n);
        char err[256];
        CHECK(isf_renderer_create(&v, &sh, &b, &surf, &o, err, sizeof err) == nullptr);
        CHECK(std::string(err).find("invalid threads") != std::string::npos);
    }
    isf_render_options o = with_threads(0); // one a core
    char err[256];
    isf_renderer* r = isf_renderer_create(&v, &sh, &b, &surf, &o, err, sizeof err);
    REQUIRE(r);
    while (!isf_renderer_step(r, 0, 0)) {
    }
    isf_stats st;
    isf_renderer_stats(r, &st);
    CHECK(st.threads >= 1);
    CHECK(st.threads <= 64);
    isf_renderer_destroy(r);
    jit().release(k.handle);
}
