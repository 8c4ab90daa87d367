// The analytic sphere (examples/sphere.isf): the renderers against the exact silhouette and depth.
#include "render_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace isf;
using namespace isf::test;


TEST_CASE("Progressive sphere: no missed pixel, dilation and depth error bounded", "[golden][sphere]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    for (int refine : {2, 1}) {
        for (auto [w, h] : {std::pair{800, 600}, std::pair{200, 150}}) {
            isf_render_options o;
            isf_render_options_default(&o);
            o.refine_leaves = refine;
            Rendered im = render(src, w, h, ISF_METHOD_PROGRESSIVE, &o);
            Compare c = compare_with_sphere(im);
            INFO("refine_leaves " << refine << ", " << w << "x" << h << ": exact hits " << c.exact_hits << ", missed "
                                  << c.missed << ", extra " << c.extra << ", max dilation " << c.max_dilation_px
                                  << " px, depth error mean " << c.mean_depth_err << " p99 " << c.p99_depth_err << " max "
                                  << c.max_depth_err << " footprints; iterations " << im.stats.iterations);
            CHECK(im.stats.done);
            CHECK(c.exact_hits > 0);
            CHECK(c.missed == 0);
            if (refine == 2) {
                // the default: leaves without a sign change are decided by the ray caster's test, so
                // the finished image is exact (measured: no extra pixel; depth error mean 1.7e-5,
                // max 3.2e-4 footprints at 800x600)
                CHECK(c.extra == 0);
                CHECK(c.mean_depth_err <= 1e-3);
                CHECK(c.max_depth_err <= 0.01);
            } else {
                // leaves shaded at their centre where no sign change is near: measured 0.81 px of
                // dilation at 800x600, 0.61 px at 200x150 (the paper reports about one pixel); depth
                // mean 0.05, 99th percentile 2.4e-4, 3e-4 wherever the ray meets the surface at more
                // than 10 degrees; only grazing rays at the silhouette are off by more
                CHECK(c.max_dilation_px <= 1.0);
                CHECK(c.mean_depth_err <= 0.1);
                CHECK(c.p99_depth_err <= 0.01);
                CHECK(c.max_depth_err_facing <= 0.01);
            }
        }
    }
}

TEST_CASE("Ray-cast sphere: no missed pixel, dilation and depth error bounded", "[golden][sphere]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    Rendered im = render(src, 400, 300, ISF_METHOD_RAYCAST);
    Compare c = compare_with_sphere(im);
    INFO("exact hits " << c.exact_hits << ", missed " << c.missed << ", extra " << c.extra << ", max dilation "
                       << c.max_dilation_px << " px, depth error mean " << c.mean_depth_err << " max " << c.max_depth_err);
    CHECK(im.stats.done);
    CHECK(c.missed == 0);
    CHECK(c.max_dilation_px <= 1.0);
    CHECK(c.max_depth_err <= 0.01); // roots refined to near machine precision (measured: 1.6e-5)
    WARN("raycast: extra " << c.extra << ", max dilation " << c.max_dilation_px << " px, depth error mean "
                           << c.mean_depth_err << " max " << c.max_depth_err);
}
