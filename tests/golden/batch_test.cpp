// Batches (docs/renderer.md "Batches"): the progressive renderer tests the children of several cells in
// one call of the batched rAA kernels, the ray caster and the reference the intervals of several rays;
// the finished image, every buffer bit for bit, and every counter are those of one cell (interval) a
// call (isf_render_options.no_batch), pruned or not, on 1 and 3 threads.
#include "render_support.hpp"

#include "compiler/jit.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace isf;
using namespace isf::test;

namespace {

isf_render_options options(bool batch, bool prune, int threads) {
    isf_render_options o;
    isf_render_options_default(&o);
    o.no_batch = !batch;
    o.no_prune = !prune;
    o.threads = threads;
    return o;
}

} // namespace

TEST_CASE("batches: every example renders the same image and work with and without batches", "[golden][batch]") {
    int n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (e.path().extension() != ".isf") continue;
        std::string src = read_text(e.path().string());
        for (bool prune : {true, false}) {
            INFO(e.path().string() << (prune ? ", pruned" : ", not pruned"));
            isf_render_options one = options(false, prune, 1), batched = options(true, prune, 1),
                               batched3 = options(true, prune, 3);
            Rendered a = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &one);
            Rendered b = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &batched);
            Rendered c = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &batched3);
            require_same_work(a, b);
            require_same_work(a, c);
        }
        n++;
    }
    CHECK(n >= 10);
}

TEST_CASE("batches: the batched point and value kernels render every example the same", "[golden][batch]") {
    // (band leaves take their pixels ISF_POINT_LANES at a time where the kernels are there: the same
    // roots, shading and counters as a pixel at a time)
    JitOptions with;
    with.point_batches = true;
    int n = 0, banded = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (e.path().extension() != ".isf") continue;
        std::string src = read_text(e.path().string());
        for (bool prune : {true, false}) {
            INFO(e.path().string() << (prune ? ", pruned" : ", not pruned"));
            isf_render_options one = options(true, prune, 1), three = options(true, prune, 3);
            Rendered a = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &one);
            Rendered b = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &one, nullptr, with);
            Rendered c = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &three, nullptr, with);
            require_same_work(a, b);
            require_same_buffers(a, c);
            banded += a.stats.band_leaves > 0;
        }
        n++;
    }
    CHECK(n >= 10);
    CHECK(banded >= n); // (most examples have band leaves at this size: the batched path ran)
}

TEST_CASE("batches: the ray caster and the reference (with samples) render the same with and without batches",
          "[golden][batch]") {
    // their rays' searches side by side (first_roots): the same tests, so the same buffers and counts
    int n = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (e.path().extension() != ".isf") continue;
        std::string src = read_text(e.path().string());
        for (int method : {ISF_METHOD_RAYCAST, ISF_METHOD_REFERENCE})
            for (bool prune : {true, false}) {
                INFO(e.path().string() << (method == ISF_METHOD_RAYCAST ? ", ray caster" : ", reference")
                                       << (prune ? ", pruned" : ", not pruned"));
                isf_render_options one = options(false, prune, 1), batched = options(true, prune, 1),
                                   batched3 = options(true, prune, 3);
                if (method == ISF_METHOD_REFERENCE) one.samples = batched.samples = batched3.samples = 5; // (25 rays: a full batch and a ragged one)
                Rendered a = render(src, 40, 30, method, &one);
                Rendered b = render(src, 40, 30, method, &batched);
                Rendered c = render(src, 40, 30, method, &batched3);
                require_same_buffers(a, b);
                require_same_evaluations(a, b);
                require_same_buffers(a, c);
                require_same_evaluations(a, c);
            }
        n++;
    }
    CHECK(n >= 10);
}

TEST_CASE("batches: a larger pruned render with choices, batched and not", "[golden][batch]") {
    // a union of spheres and a box: most cells are specialised, and their children share it
    std::string src = "fn ball(q, c, r) = length(q - c) - r;\n"
                      "surface = min(min(ball(p, [0.5, 0, 0], 0.4), ball(p, [-0.5, 0.1, 0], 0.35)),\n"
                      "              max(max(abs(p.x), abs(p.y + 0.6)), abs(p.z)) - 0.3);\n";
    isf_render_options one = options(false, true, 1), batched = options(true, true, 1);
    Rendered a = render(src, 320, 240, ISF_METHOD_PROGRESSIVE, &one);
    Rendered b = render(src, 320, 240, ISF_METHOD_PROGRESSIVE, &batched);
    require_same_work(a, b);
    CHECK(a.stats.raa_evals > 10000);
}

TEST_CASE("batches: a surface with too many values alive at once gets no batched kernel", "[golden][batch]") {
    // 700 values, each read twice, far apart: all of them alive at once
    std::string lets, fwd, back;
    for (int i = 0; i < 700; i++) {
        lets += "let a" + std::to_string(i) + " = p.x * " + std::to_string(1.0 + i * 1e-4) + " + p.y;\n";
        fwd += (i ? " + a" : "a") + std::to_string(i);
        back = (i ? "a" + std::to_string(i) + " * " : "a0 * ") + back;
    }
    std::string src = lets + "surface = length(p) - 1 + 1e-9 * (" + fwd + ") * 1e-9 * (" + back + "1);\n";
    auto fr = compile_ok(src);
    INFO("slots needed: " << raa_batch_slots(fr->graph));
    CHECK(raa_batch_slots(fr->graph) > kMaxBatchSlots);
    Kernels k = kernels(fr->graph);
    CHECK(k.raa_batch == nullptr);
    CHECK(k.raa_batch_spec == nullptr);
    jit().release(k.handle);
    // it renders, one cell a call
    isf_render_options o = options(true, true, 1);
    Rendered r = render(src, 32, 24, ISF_METHOD_PROGRESSIVE, &o);
    CHECK(r.stats.raa_evals > 0);
    // an ordinary surface needs few slots
    auto small = compile_ok("surface = min(length(p) - 1, length(p - [1, 0, 0]) - 0.5);\n");
    CHECK(raa_batch_slots(small->graph) <= 16);
    Kernels ks = kernels(small->graph);
    CHECK(ks.raa_batch != nullptr);
    CHECK(ks.raa_batch_spec != nullptr);
    jit().release(ks.handle);
}
