// Pruning in the renderer (docs/renderer.md "Pruning"): every buffer of a pruned render equals the
// unpruned one's, bit for bit, on every example with choices and on scenes made for it (choices that
// flip between neighbouring cells, a union of 1000 spheres in a table too small for it); and pruning
// does skip nodes.
#include "render_support.hpp"

#include "isf/kernel.h" // (ISF_SPEC_LOOP_NODES)

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <sstream>

using namespace isf;
using namespace isf::test;

namespace {

isf_render_options options(bool prune, uint64_t spec_bytes = 0) {
    isf_render_options o;
    isf_render_options_default(&o);
    o.no_prune = !prune;
    o.max_spec_bytes = spec_bytes;
    return o;
}

Rendered render_with(const std::string& src, int w, int h, bool prune, uint64_t spec_bytes = 0) {
    isf_render_options o = options(prune, spec_bytes);
    return render(src, w, h, ISF_METHOD_PROGRESSIVE, &o);
}

// Renders of one compiled scene with each of the options.
std::vector<Rendered> renders(const std::string& src, int w, int h, const std::vector<isf_render_options>& opts,
                              const JitOptions& jo = {}) {
    auto fr = compile_ok(src);
    Kernels k = kernels(fr->graph, Jit::Cpu::Host, jo);
    std::vector<double> params = default_params(fr->graph);
    isf_view v = view_of(fr->scene, w, h);
    isf_shading sh = shading_of(fr->scene);
    isf_bounds b = bounds_of(fr->scene);
    isf_kernels surf = kernels_c(k, params);
    std::vector<Rendered> out;
    for (const isf_render_options& o : opts) {
        char err[256];
        isf_renderer* r = isf_renderer_create(&v, &sh, &b, &surf, &o, err, sizeof err);
        REQUIRE(r);
        while (!isf_renderer_step(r, 0, 0)) {
        }
        out.emplace_back();
        take(r, out.back());
        isf_renderer_destroy(r);
    }
    jit().release(k.handle);
    return out;
}

// Every buffer, bit for bit (the renders are deterministic: the same cells in the same order).
// The same image, bit for bit, from nearly the same work.  A specialised range is at least as narrow
// as the plain one, and its width now decides more than whether a cell is excluded: a cell's test also
// excludes halves of its split and takes band leaves (docs/renderer.md).  So where a specialised range
// is narrower, the pruned render may skip a test that the unpruned one makes (transforms.isf at 96 x
// 72: one half, 10188 evaluations against 10189), and never changes a pixel by it on these scenes.
void require_same(const Rendered& a, const Rendered& b) {
    require_same_buffers(a, b);
    auto close = [](uint64_t x, uint64_t y) { return (x > y ? x - y : y - x) <= 2 + (x + y) / 2000; };
    CHECK(close(a.stats.iterations, b.stats.iterations));
    CHECK(close(a.stats.raa_evals, b.stats.raa_evals));
    CHECK(close(a.stats.point_evals, b.stats.point_evals));
    CHECK(close(a.stats.value_evals, b.stats.value_evals));
}

double mean_live(const Rendered& r) { return double(r.stats.live_nodes) / double(r.stats.raa_evals); }

std::string union_of_spheres(int k) {
    std::ostringstream s;
    s << "// " << k * k * k << " spheres on a grid\n";
    int n = 0;
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++)
            for (int l = 0; l < k; l++, n++) {
                double sp = 2.0 / k, x = -1 + sp * (i + 0.5), y = -1 + sp * (j + 0.5), z = -1 + sp * (l + 0.5);
                s << "let s" << n << " = " << (n ? "min(s" + std::to_string(n - 1) + ", " : "") << "length(p - [" << x << ", "
                  << y << ", " << z << "]) - " << 0.4 * sp << (n ? ")" : "") << ";\n";
            }
    s << "surface = s" << n - 1 << ";\n"
      << "camera { eye = [2.6, 2.0, -3.4]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 40; }\n"
      << "bounds box { min = [-1.1, -1.1, -1.1]; max = [1.1, 1.1, 1.1]; }\n";
    return s.str();
}

} // namespace

TEST_CASE("Pruned renders equal unpruned ones on every example with choices", "[golden][prune]") {
    int with_choices = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(source_path("examples"))) {
        if (e.path().extension() != ".isf") continue;
        std::string src = read_text(e.path().string());
        INFO(e.path().string());
        Rendered a = render_with(src, 96, 72, true), b = render_with(src, 96, 72, false);
        require_same(a, b);
        CHECK(b.stats.specs == 0);
        if (a.stats.graph_nodes == 0) { // no choice: nothing to prune
            CHECK(a.stats.specs == 0);
            continue;
        }
        with_choices++;
        CHECK(a.stats.specs >= 1);
        CHECK(mean_live(a) <= mean_live(b));
    }
    CHECK(with_choices >= 4);
}

TEST_CASE("The ray caster and the reference prune along their rays, to the same image", "[golden][prune]") {
    std::string src = read_text(source_path("examples/csg.isf"));
    for (int method : {ISF_METHOD_RAYCAST, ISF_METHOD_REFERENCE}) {
        INFO("method " << method);
        isf_render_options on = options(true), off = options(false);
        on.method = off.method = method;
        auto r = renders(src, 64, 48, {on, off});
        require_same(r[0], r[1]);
        CHECK(r[0].stats.specs > 1);
        CHECK(mean_live(r[0]) < mean_live(r[1]));
    }
}

TEST_CASE("Choices that flip between neighbouring cells", "[golden][prune]") {
    // Two spheres side by side touching the image's centre line, and a third behind them: cells left
    // of the line keep one, right of it the other, behind the front ones the third; near the line
    // both stay.
    const std::string src = "let l = length(p - [-0.55, 0, 0]) - 0.5;\n"
                            "let r = length(p - [0.55, 0, 0]) - 0.5;\n"
                            "let back = length(p - [0, 0, 2]) - 1.2;\n"
                            "surface = min(min(l, r), back);\n"
                            "camera { eye = [0, 0, -4]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 45; }\n"
                            "bounds box { min = [-1.3, -1.3, -0.6]; max = [1.3, 1.3, 3.3]; }\n";
    Rendered a = render_with(src, 128, 96, true), b = render_with(src, 128, 96, false);
    require_same(a, b);
    CHECK(a.stats.specs >= 4); // the root, left, right, back (and combinations)
    CHECK(mean_live(a) < 0.8 * mean_live(b));
    long covered = 0;
    for (float c : a.coverage) covered += c != 0;
    CHECK(covered > a.w * a.h / 8);
}

TEST_CASE("A union of 1000 spheres: pruned, and the specialisations bounded", "[golden][prune][slow]") {
    std::string src = union_of_spheres(10);
    const uint64_t bound = 256 << 10; // 256 KiB: far fewer than this scene would make
    auto r = renders(src, 64, 48, {options(false), options(true), options(true, bound)});
    const Rendered &full = r[0], &pruned = r[1], &bounded = r[2];
    require_same(pruned, full);
    require_same(bounded, full);
    CHECK(mean_live(pruned) < 0.7 * mean_live(full)); // (at 64 x 48 a pixel's cell holds many spheres)
    CHECK(pruned.stats.specs_refused == 0);
    CHECK(bounded.stats.spec_bytes <= bound);
    CHECK(bounded.stats.specs_refused > 0);
    CHECK(bounded.stats.specs < pruned.stats.specs);
    CHECK(mean_live(bounded) < mean_live(full));
    INFO("live nodes an evaluation: " << mean_live(full) << " unpruned, " << mean_live(pruned) << " pruned ("
                                      << pruned.stats.specs << " specialisations, " << pruned.stats.spec_bytes
                                      << " bytes), " << mean_live(bounded) << " in " << bound << " bytes");
    SUCCEED();
}

TEST_CASE("Without the plain rAA kernels (JitOptions::plain_raa off), the same images and counters", "[golden][prune]") {
    // A graph with choices then has no plain rAA kernels, and the renderer's plain ranges (no_prune,
    // the first look along the view) come from the specialised kernel under the root: the same doubles.
    std::vector<isf_render_options> opts;
    for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST})
        for (int prune : {1, 0})
            for (int batch : {1, 0}) {
                isf_render_options o = options(prune != 0);
                o.method = method;
                o.no_batch = !batch;
                o.threads = 1;
                opts.push_back(o);
            }
    opts.push_back(options(true));
    opts.back().threads = 2;
    JitOptions without;
    without.plain_raa = false;
    int compared = 0;
    for (const char* name : {"examples/csg.isf", "examples/transforms.isf", "examples/blend.isf"}) {
        std::string src = read_text(source_path(name));
        INFO(name);
        auto fr = compile_ok(src);
        Kernels k = kernels(fr->graph, Jit::Cpu::Host, without);
        CHECK((k.prune != nullptr) == (k.raa == nullptr)); // (a graph without choices keeps them)
        CHECK((k.prune != nullptr) == (k.raa_batch == nullptr));
        if (k.prune) CHECK(k.raa_batch_spec != nullptr);
        jit().release(k.handle);
        auto a = renders(src, 80, 60, opts), b = renders(src, 80, 60, opts, without);
        for (size_t i = 0; i < opts.size(); i++) {
            INFO("options " << i);
            require_same_buffers(a[i], b[i]);
            compared++;
            if (opts[i].threads > 1) continue; // (the counters of threads depend on their schedule)
            CHECK(a[i].stats.raa_evals == b[i].stats.raa_evals);
            CHECK(a[i].stats.iterations == b[i].stats.iterations);
            CHECK(a[i].stats.value_evals == b[i].stats.value_evals);
        }
    }
    CHECK(compared == 3 * 9);
}

TEST_CASE("The preview's point kernel (JitOptions::fast_point) gives the same images and counters", "[golden][prune]") {
    // A union of 60 spheres at scattered centres (no subexpression shared between them): a graph with
    // choices past kFastCodegenPointNodes, whose plain point kernel fast_point compiles with the backend
    // that does not optimise; the same IR, so the same doubles.
    std::ostringstream s;
    s << "let u0 = sphere(translate(p, [0, 0, 0]), 0.3);\n";
    for (int i = 1; i < 60; i++)
        s << "let u" << i << " = min(u" << i - 1 << ", sphere(translate(p, [" << 0.031 * ((i * 37) % 61) - 0.9 << ", "
          << 0.029 * ((i * 53) % 59) - 0.85 << ", " << 0.027 * ((i * 71) % 67) - 0.9 << "]), " << 0.12 + 0.002 * i
          << "));\n";
    s << "surface = u59;\ncamera { eye = [0, 0.4, -3.2]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 45; }\n";
    std::string src = s.str();
    auto fr = compile_ok(src);
    REQUIRE(fr->graph.size() > ISF_SPEC_LOOP_NODES); // (kFastCodegenPointNodes, codegen.hpp)
    JitOptions fast;
    fast.fast_point = true;
    Kernels k = kernels(fr->graph, Jit::Cpu::Host, fast);
    REQUIRE(k.prune != nullptr);
    jit().release(k.handle);
    std::vector<isf_render_options> opts;
    for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST, ISF_METHOD_REFERENCE}) {
        isf_render_options o = options(true);
        o.method = method;
        o.threads = 1;
        opts.push_back(o);
    }
    auto a = renders(src, 64, 48, opts), b = renders(src, 64, 48, opts, fast);
    for (size_t i = 0; i < opts.size(); i++) {
        INFO("method " << opts[i].method);
        require_same_buffers(a[i], b[i]);
        CHECK(a[i].stats.point_evals == b[i].stats.point_evals);
        CHECK(a[i].stats.point_evals > 0);
        CHECK(a[i].stats.iterations == b[i].stats.iterations);
    }
}
