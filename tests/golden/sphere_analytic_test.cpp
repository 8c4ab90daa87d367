// The analytic sphere (examples/sphere.isf): the renderers against the exact silhouette and depth.
#include "render_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace isf;
using namespace isf::test;

namespace {

struct Compare {
    long exact_hits = 0, missed = 0, extra = 0;
    double max_dilation_px = 0; // how far outside the silhouette an extra pixel's ray passes
    double max_depth_err = 0, mean_depth_err = 0, p99_depth_err = 0; // in pixel footprints at that depth
    double max_depth_err_facing = 0; // where the ray meets the surface at more than 10 degrees
    long depth_n = 0;
};

Compare compare_with_exact(const Rendered& im) {
    Compare c;
    std::vector<double> errs;
    const double centre[3] = {0, 0, 0};
    double pu = std::sqrt(im.cam.pu[0] * im.cam.pu[0] + im.cam.pu[1] * im.cam.pu[1] + im.cam.pu[2] * im.cam.pu[2]);
    for (int j = 0; j < im.h; j++)
        for (int i = 0; i < im.w; i++) {
            size_t p = size_t(j) * im.w + i;
            double miss;
            double t = sphere_hit(im.cam, i, j, centre, 1.0, &miss);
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
                double s = std::fabs(x[0] * d[0] + x[1] * d[1] + x[2] * d[2]) / dl; // |x| = 1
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

} // namespace

TEST_CASE("Progressive sphere: no missed pixel, dilation and depth error bounded", "[golden][sphere]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    for (auto [w, h] : {std::pair{800, 600}, std::pair{200, 150}}) {
        Rendered im = render(src, w, h);
        Compare c = compare_with_exact(im);
        INFO(w << "x" << h << ": exact hits " << c.exact_hits << ", missed " << c.missed << ", extra " << c.extra
               << ", max dilation " << c.max_dilation_px << " px, depth error mean " << c.mean_depth_err << " max "
               << c.max_depth_err << " footprints; iterations " << im.stats.iterations);
        CHECK(im.stats.done);
        CHECK(c.exact_hits > 0);
        CHECK(c.missed == 0);
        // measured: 0.81 px at 800x600, 0.61 px at 200x150 (the paper reports about one pixel)
        CHECK(c.max_dilation_px <= 1.0);
        // depth, in pixel footprints: leaves are refined along their pixel's ray (measured: mean 0.05,
        // 99th percentile 2.4e-4, 3e-4 wherever the ray meets the surface at more than 10 degrees;
        // only grazing rays at the silhouette, under 1% of the pixels, are off by more)
        CHECK(c.mean_depth_err <= 0.1);
        CHECK(c.p99_depth_err <= 0.01);
        CHECK(c.max_depth_err_facing <= 0.01);
        WARN(w << "x" << h << ": extra " << c.extra << ", max dilation " << c.max_dilation_px << " px, depth error mean "
               << c.mean_depth_err << " p99 " << c.p99_depth_err << " max " << c.max_depth_err << " facing max "
               << c.max_depth_err_facing);
    }
}

TEST_CASE("Ray-cast sphere: no missed pixel, dilation and depth error bounded", "[golden][sphere]") {
    std::string src = read_text(source_path("examples/sphere.isf"));
    Rendered im = render(src, 400, 300, ISF_METHOD_RAYCAST);
    Compare c = compare_with_exact(im);
    INFO("exact hits " << c.exact_hits << ", missed " << c.missed << ", extra " << c.extra << ", max dilation "
                       << c.max_dilation_px << " px, depth error mean " << c.mean_depth_err << " max " << c.max_depth_err);
    CHECK(im.stats.done);
    CHECK(c.missed == 0);
    CHECK(c.max_dilation_px <= 1.0);
    CHECK(c.max_depth_err <= 0.01); // roots refined to near machine precision (measured: 1.6e-5)
    WARN("raycast: extra " << c.extra << ", max dilation " << c.max_dilation_px << " px, depth error mean "
                           << c.mean_depth_err << " max " << c.max_depth_err);
}
