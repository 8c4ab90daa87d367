// The error metrics of isf/metrics.h on images whose answers are known.
#include "isf/metrics.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

namespace {

struct Img {
    int w, h;
    std::vector<float> rgb, depth;
    Img(int w_, int h_) : w(w_), h(h_), rgb(size_t(3 * w_ * h_), 0.0f), depth(size_t(w_ * h_), INFINITY) {}
    void cover(int i0, int i1, int j0, int j1, float d, float shade) {
        for (int j = j0; j <= j1; j++)
            for (int i = i0; i <= i1; i++) {
                depth[size_t(j * w + i)] = d;
                for (int c = 0; c < 3; c++) rgb[size_t(3 * (j * w + i) + c)] = shade;
            }
    }
};

isf_metrics cmp(const Img& t, const Img& r, double angle) {
    isf_metrics m;
    REQUIRE(isf_compare_images(t.w, t.h, t.rgb.data(), t.depth.data(), r.rgb.data(), r.depth.data(), angle, &m) == 0);
    return m;
}

} // namespace

TEST_CASE("Metrics: coverage, silhouette, depth and shading error of known images", "[unit][metrics]") {
    Img ref(10, 10), test(10, 10);
    ref.cover(3, 6, 3, 6, 10.0f, 0.5f);   // a 4 x 4 square at depth 10
    test.cover(3, 7, 3, 6, 10.05f, 0.5f); // one column wider, 0.05 deeper
    test.depth[size_t(3 * 10 + 3)] = 10.2f;
    // erosion: one reference pixel the test misses
    test.depth[size_t(6 * 10 + 6)] = INFINITY;
    isf_metrics m = cmp(test, ref, 0.01); // footprint at depth 10: 0.1
    CHECK(m.pixels == 100);
    CHECK(m.ref_covered == 16);
    CHECK(m.test_covered == 19);
    CHECK(m.dilation == 4);
    CHECK(m.erosion == 1);
    CHECK(m.coverage_error == Approx(100.0 * 5 / 16));
    CHECK(m.dilation_pct == Approx(25.0));
    CHECK(m.silhouette == 12); // the square's outline
    CHECK(m.dilation_px == Approx(4.0 / 12));
    CHECK(m.erosion_px == Approx(1.0 / 12));
    CHECK(m.depth_pixels == 15);
    // 14 pixels off by half a footprint, one by two
    CHECK(m.depth_mean == Approx((14 * 0.5 + 2.0) / 15).epsilon(1e-5));
    CHECK(m.depth_p95 == Approx(2.0).epsilon(1e-5)); // the nearest rank: the 15th of 15
    CHECK(m.depth_max == Approx(2.0).epsilon(1e-5));
    // shading: the 4 extra pixels are 0.5 against 0 in 3 channels of 100 pixels (the missing one kept
    // its colour: only the depth says what is covered)
    double mse = 4 * 3 * 0.25 / 300.0;
    CHECK(m.rmse == Approx(std::sqrt(mse)));
    CHECK(m.psnr == Approx(10 * std::log10(1 / mse)));
}

TEST_CASE("Metrics: identical images, empty references, the image border, bad arguments", "[unit][metrics]") {
    Img a(8, 6);
    a.cover(0, 7, 0, 5, 3.0f, 0.25f); // the whole image: no outline inside it
    isf_metrics m = cmp(a, a, 0.002);
    CHECK(m.coverage_error == 0);
    CHECK(m.silhouette == 0);
    CHECK(m.dilation_px == 0);
    CHECK(m.depth_max == 0);
    CHECK(m.rmse == 0);
    CHECK(std::isinf(m.psnr));

    Img empty(8, 6), one(8, 6);
    one.cover(2, 2, 2, 2, 1.0f, 1.0f);
    m = cmp(one, empty, 0.002);
    CHECK(m.ref_covered == 0);
    CHECK(m.dilation == 1);
    CHECK(m.coverage_error == Approx(100.0 / 48)); // of all pixels, when the reference covers none
    CHECK(m.depth_pixels == 0);
    CHECK(m.depth_mean == 0);

    // the 95th percentile by nearest rank, over 40 pixels: 38 off by 1 footprint, 2 by 10
    Img r40(40, 1), t40(40, 1);
    r40.cover(0, 39, 0, 0, 100.0f, 0.5f);
    t40.cover(0, 39, 0, 0, 101.0f, 0.5f);
    t40.depth[5] = t40.depth[9] = 110.0f;
    m = cmp(t40, r40, 0.01);
    CHECK(m.depth_p95 == Approx(1.0).epsilon(1e-4));
    CHECK(m.depth_max == Approx(10.0).epsilon(1e-4));

    // NaN and values outside [0, 1] in the shaded image are clamped, never propagated
    Img nan = one;
    nan.rgb[0] = NAN;
    nan.rgb[1] = 7.0f;
    m = cmp(nan, one, 0.002);
    CHECK(std::isfinite(m.rmse));
    CHECK(m.rmse == Approx(std::sqrt(1.0 / 144)));

    isf_metrics out;
    CHECK(isf_compare_images(0, 6, a.rgb.data(), a.depth.data(), a.rgb.data(), a.depth.data(), 0.01, &out) == -1);
    CHECK(isf_compare_images(8, 6, a.rgb.data(), nullptr, a.rgb.data(), a.depth.data(), 0.01, &out) == -1);
    CHECK(isf_compare_images(8, 6, a.rgb.data(), a.depth.data(), a.rgb.data(), a.depth.data(), 0.0, &out) == -1);
    CHECK(isf_compare_images(8, 6, a.rgb.data(), a.depth.data(), a.rgb.data(), a.depth.data(), NAN, &out) == -1);
}
