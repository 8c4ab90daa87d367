// The stress tests' own checks can fail: an unsound rAA kernel is caught by the sampling, a NaN or a
// covered pixel without a depth by the buffer check, a dropped pixel by the coverage comparison.
#include "stress_support.hpp"

using namespace isf;
using namespace isf::test;

namespace {

isf_raa_fn g_real = nullptr;
// the compiled kernel's range shrunk to its centre: unsound wherever f varies over the cell
void centre_only(const isf_raa xyz[3], const double* params, isf_raa* out) {
    g_real(xyz, params, out);
    out->u = out->v = out->t = out->k = 0;
    out->lo = out->hi = out->c;
}

} // namespace

TEST_CASE("Stress checks: each check catches what it is for", "[stress][checks][fast]") {
    const std::string src = "surface = length(p) - 1;\nbounds sphere { center = [0, 0, 0]; radius = 1.5; }\n";
    SceneRenderer sr(src, 32, 24);
    g_real = sr.k.raa;
    Soundness bad = sample_cells(src, 32, 24, 100, 16, 1, nullptr, centre_only);
    CHECK(bad.outside > 0);
    CHECK(bad.first != "");
    Soundness good = sample_cells(src, 32, 24, 100, 16);
    CHECK(good.outside == 0);

    Rendered im = sr.finish();
    REQUIRE(buffer_problem(im) == "");
    Rendered nan_rgb = im, no_depth = im, dropped = im;
    nan_rgb.rgb[5] = NAN;
    CHECK(buffer_problem(nan_rgb) != "");
    size_t p = 12 * 32 + 16; // the centre: covered
    REQUIRE(im.coverage[p] == 1);
    no_depth.depth[p] = INFINITY;
    CHECK(buffer_problem(no_depth) != "");
    dropped.coverage[p] = 0;
    CHECK(cover_diff(dropped, im).dropped == 1);
}
