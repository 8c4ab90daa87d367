// The level of detail in renders (isf_render_options.lod, docs/renderer.md "Level of detail"): off or
// without octaves, the exact images; on, the renderers agree on the same surface, and that surface
// lies within the stated bound of the exact one.
#include "render_support.hpp"

#include "isf/noise.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace isf;
using namespace isf::test;

namespace {

isf_render_options with_lod(double lod) {
    isf_render_options o;
    isf_render_options_default(&o);
    o.lod = lod;
    return o;
}

} // namespace

TEST_CASE("Level of detail: on a surface without octaves, the same image and work", "[golden][lod]") {
    for (const char* name : {"examples/csg.isf", "examples/paper/fig7_sparse.isf"}) {
        INFO(name);
        std::string src = read_text(source_path(name));
        isf_render_options on = with_lod(1);
        Rendered a = render(src, 96, 72), b = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &on);
        require_same_work(a, b);
        Rendered ra = render(src, 64, 48, ISF_METHOD_RAYCAST), rb = render(src, 64, 48, ISF_METHOD_RAYCAST, &on);
        require_same_buffers(ra, rb);
    }
}

TEST_CASE("Level of detail: 0 is the exact surface", "[golden][lod]") {
    std::string src = read_text(source_path("bench/scenes/fbm8.isf"));
    isf_render_options zero = with_lod(0);
    Rendered a = render(src, 96, 72), b = render(src, 96, 72, ISF_METHOD_PROGRESSIVE, &zero);
    require_same_work(a, b);
}

TEST_CASE("Level of detail: the renderers agree, and the surface is within its bound of the exact one",
          "[golden][lod][agreement]") {
    std::string src = read_text(source_path("bench/scenes/fbm12.isf"));
    const int W = 160, H = 120;
    const double E = 0.5;
    isf_render_options lod = with_lod(E);
    Rendered exact = render(src, W, H), prog = render(src, W, H, ISF_METHOD_PROGRESSIVE, &lod),
             ray = render(src, W, H, ISF_METHOD_RAYCAST, &lod), ref = render(src, W, H, ISF_METHOD_REFERENCE, &lod),
             full = render(src, W, H, ISF_METHOD_REFERENCE);
    REQUIRE(prog.stats.done);
    long cov = covered(ref), full_cov = covered(full), prog_missed = 0, prog_diff = 0, ray_missed = 0, err = 0;
    for (size_t p = 0; p < ref.coverage.size(); p++) {
        bool r = ref.coverage[p] != 0;
        prog_diff += (prog.coverage[p] != 0) != r;
        prog_missed += r && prog.coverage[p] == 0;
        ray_missed += r && ray.coverage[p] == 0;
        err += r != (full.coverage[p] != 0);
    }
    INFO("covered: the reference under the level of detail " << cov << ", the exact one " << full_cov
                                                              << "; the progressive render differs at " << prog_diff
                                                              << " (missed " << prog_missed << "), against the exact reference "
                                                              << err);
    CHECK(cov > 5000);
    // the same surface: the progressive render and the ray caster miss nothing of their reference, and
    // differ from it at a few silhouette pixels (as on the examples)
    CHECK(prog_missed == 0);
    CHECK(ray_missed == 0);
    CHECK(prog_diff <= 0.002 * cov);
    // against the exact surface: within 0.5 % of the covered pixels (issue 18's goal at E = 0.5)
    CHECK(err <= 0.005 * full_cov);
    // and less work than the exact render
    CHECK(prog.stats.raa_evals < exact.stats.raa_evals);

    // The stated bound: where the level of detail's surface is (f_E = 0 at the reference's hits), the
    // exact f is at most the dropped octaves' amplitude bound: 0.2 * ISF_PERLIN_BOUND * their gains.
    auto fr = compile_ok(src);
    Interpreter interp(fr->graph);
    std::vector<double> none = default_params(fr->graph);
    const isf_camera& cam = ref.cam;
    double pu = std::sqrt(cam.pu[0] * cam.pu[0] + cam.pu[1] * cam.pu[1] + cam.pu[2] * cam.pu[2]);
    long checked = 0, over = 0, cut = 0;
    double worst = 0;
    for (int j = 0; j < H; j++)
        for (int i = 0; i < W; i++) {
            size_t px = size_t(j) * W + i;
            if (ref.coverage[px] == 0) continue;
            double d[3], dl = 0, p[3];
            for (int k = 0; k < 3; k++) d[k] = (i + 0.5) * cam.pu[k] + (j + 0.5) * cam.pv[k] + cam.pt[k], dl += d[k] * d[k];
            dl = std::sqrt(dl);
            for (int k = 0; k < 3; k++) p[k] = cam.o[k] + ref.depth[px] * d[k] / dl;
            double t = 0; // the depth along the view
            for (int k = 0; k < 3; k++) t += (p[k] - cam.o[k]) * cam.forward[k];
            // (fbm(p * 3): the stretch 3.)  Where the cut changes with the depth the surface has a step:
            // a root there is a point of the step's wall, within the bound of the coarser side, so the
            // bound is the cut's at a footprint a little larger (it differs only within 1e-6 of a step).
            int kept, dropped;
            double F = 3 * E * pu * t * (1 + 1e-6);
            isf_fractal_lod_cut(F, F, 12, 2.0, &kept, &dropped);
            double tail = 0, amp = 1;
            for (int o = 0; o < 12; o++, amp *= 0.5)
                if (o >= kept) tail += amp;
            double bound = 0.2 * ISF_PERLIN_BOUND * tail + 1e-9; // (the reference's root: near machine precision)
            double f = interp.point(p, none.data()).value;
            checked++;
            cut += dropped > 0;
            over += std::fabs(f) > bound;
            worst = std::max(worst, std::fabs(f) / bound);
        }
    INFO("hits " << checked << ", with octaves dropped " << cut << ", |f| over the bound " << over
                 << "; the largest |f| is " << worst << " of its bound");
    CHECK(cut > checked / 2);
    CHECK(over == 0);
}
