// Band leaves (docs/renderer.md, "Band leaves"): a cell whose range shows a thin sheet across it is
// finished pixel by pixel, each pixel's root bracketed in its band.  The image must be as exact as
// with leaves of a pixel: against the exact sphere, against the same render without band leaves on
// every example, and with the same coverage as the reference.
#include "render_support.hpp"

#include <catch2/catch.hpp>

using namespace isf;
using namespace isf::test;

namespace {

isf_render_options without_bands() {
    isf_render_options o;
    isf_render_options_default(&o);
    o.no_band_leaves = 1;
    return o;
}

double pixel_len(const Rendered& r) {
    return std::sqrt(r.cam.pu[0] * r.cam.pu[0] + r.cam.pu[1] * r.cam.pu[1] + r.cam.pu[2] * r.cam.pu[2]);
}

} // namespace

TEST_CASE("Band leaves: the sphere as exact as with leaves of a pixel, for fewer tests", "[golden][band]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    isf_render_options nb = without_bands();
    for (int size : {1, 4}) {
        int w = 160 * size, h = 120 * size;
        Rendered band = render(src, w, h), plain = render(src, w, h, ISF_METHOD_PROGRESSIVE, &nb);
        INFO(w << " x " << h << ": band leaves " << band.stats.band_leaves << " of " << band.stats.leaves << " leaves, "
               << band.stats.band_searches << " of their pixels by the ray test; rAA evaluations "
               << band.stats.raa_evals << " against " << plain.stats.raa_evals);
        CHECK(band.stats.done);
        CHECK(band.stats.band_leaves > 0);
        CHECK(band.stats.band_leaves <= band.stats.leaves);
        CHECK(plain.stats.band_leaves == 0);
        CHECK(plain.stats.band_searches == 0);
        CHECK(band.stats.raa_evals < plain.stats.raa_evals);
        Compare cb = compare_with_sphere(band), cp = compare_with_sphere(plain);
        INFO("depth error in footprints: band max " << cb.max_depth_err << " mean " << cb.mean_depth_err
                                                   << "; without max " << cp.max_depth_err << " mean " << cp.mean_depth_err);
        // the same pixels as the exact sphere's, and as without band leaves
        CHECK(cb.missed == 0);
        CHECK(cb.extra == cp.extra);
        CHECK(covered(band) == covered(plain));
        // each pixel's root is refined to 1/1000 of a bracket at most a footprint deep (measured:
        // max 2.7e-4 footprints at 400 x 300 with and without)
        CHECK(cb.max_depth_err <= 0.01);
        CHECK(cb.mean_depth_err <= 2 * cp.mean_depth_err + 1e-6);
    }
}

TEST_CASE("Band leaves: every example renders what it renders without them", "[golden][band]") {
    isf_render_options nb = without_bands();
    long total_bands = 0;
    for (const std::string& f : example_files()) {
        std::string src = read_text(f);
        Rendered band = render(src, 200, 150), plain = render(src, 200, 150, ISF_METHOD_PROGRESSIVE, &nb);
        total_bands += long(band.stats.band_leaves);
        long cov = covered(plain), diff = 0, both = 0, close = 0, far = 0;
        double pu = pixel_len(plain);
        for (size_t p = 0; p < plain.coverage.size(); p++) {
            bool a = band.coverage[p] != 0, b = plain.coverage[p] != 0;
            diff += a != b;
            if (!(a && b)) continue;
            both++;
            // depth within a hundredth of a footprint, and never more than one apart (both are roots of
            // the pixel's ray in a bracket at most a footprint deep, in front of which nothing is)
            double e = std::fabs(band.depth[p] - plain.depth[p]) / (plain.depth[p] * pu);
            close += e <= 0.01;
            far += e > 1.0;
        }
        INFO(f << ": " << band.stats.band_leaves << " band leaves (" << band.stats.band_searches
               << " pixels by the ray test); coverage differs at " << diff << " of " << cov << "; depth within 0.01 footprint at "
               << close << " of " << both << ", more than a footprint apart at " << far);
        CHECK(band.stats.done);
        CHECK(diff <= 0.002 * cov + 2);
        CHECK(close >= 0.98 * both);
        CHECK(far <= 0.002 * both + 1);
    }
    CHECK(total_bands > 0);
}

TEST_CASE("Band leaves: off for the paper's rules, and the same image on any number of threads", "[golden][band]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    isf_render_options o;
    isf_render_options_default(&o);
    o.leaf_depth = 0; // the paper's leaves: no depth bound, so no band is thin enough by definition
    CHECK(render(src, 160, 120, ISF_METHOD_PROGRESSIVE, &o).stats.band_leaves == 0);
    isf_render_options_default(&o);
    for (int refine : {0, 1}) { // leaves shaded at their centre, or without the ray test
        o.refine_leaves = refine;
        CHECK(render(src, 160, 120, ISF_METHOD_PROGRESSIVE, &o).stats.band_leaves == 0);
    }
    Rendered one, three;
    isf_render_options_default(&o);
    o.threads = 1;
    one = render(src, 160, 120, ISF_METHOD_PROGRESSIVE, &o);
    o.threads = 3;
    three = render(src, 160, 120, ISF_METHOD_PROGRESSIVE, &o);
    CHECK(one.stats.band_leaves > 0);
    CHECK(one.stats.band_leaves == three.stats.band_leaves);
    require_same_buffers(one, three);
}
