// The benchmarks' chart renderer (bench/plot.hpp): image size and values, where data lands, skipped
// points, empty and degenerate charts, text.  With ISF_PLOT_DEMO=path.png set, also writes a demo chart.
#include "image_io.hpp"
#include "plot.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <limits>

using namespace isf::plot;

namespace {

struct Img {
    int w, h;
    std::vector<float> px;
    const float* at(int x, int y) const { return &px[(size_t(y) * w + x) * 3]; }
};
Img draw(const Chart& c) { return {c.width, c.height, render(c)}; }

double dist(const float* p, const std::array<float, 3>& c) {
    return std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]));
}
// Whether a pixel within r of (x, y) has colour c (to within 0.05).
bool colour_near(const Img& im, double x, double y, const std::array<float, 3>& c, int r = 2) {
    int cx = int(std::lround(x)), cy = int(std::lround(y));
    for (int yy = cy - r; yy <= cy + r; yy++)
        for (int xx = cx - r; xx <= cx + r; xx++)
            if (xx >= 0 && yy >= 0 && xx < im.w && yy < im.h && dist(im.at(xx, yy), c) < 0.05) return true;
    return false;
}
int dark_pixels(const Img& im, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = std::max(y0, 0); y < std::min(y1, im.h); y++)
        for (int x = std::max(x0, 0); x < std::min(x1, im.w); x++)
            n += im.at(x, y)[0] + im.at(x, y)[1] + im.at(x, y)[2] < 1.0f;
    return n;
}
void check_values(const Img& im) {
    REQUIRE(im.px.size() == size_t(im.w) * im.h * 3);
    size_t bad = 0;
    for (float v : im.px) bad += !(std::isfinite(v) && v >= 0.0f && v <= 1.0f);
    REQUIRE(bad == 0);
}
void check_frame(const Frame& f, const Chart& c) {
    REQUIRE((std::isfinite(f.x0) && std::isfinite(f.x1) && f.x0 < f.x1));
    REQUIRE((std::isfinite(f.y0) && std::isfinite(f.y1) && f.y0 < f.y1));
    if (c.logx) REQUIRE(f.x0 > 0);
    if (c.logy) REQUIRE(f.y0 > 0);
    REQUIRE((0 < f.left && f.left < f.right && f.right < c.width));
    REQUIRE((0 < f.top && f.top < f.bottom && f.bottom < c.height));
}

Chart two_series() {
    Chart c;
    c.title = "Error against time";
    c.xlabel = "time (s)";
    c.ylabel = "relative error";
    c.series.push_back({"rAA", {0.01, 0.1, 1, 10}, {0.5, 0.05, 0.004, 0.0003}});
    c.series.push_back({"interval", {0.02, 0.2, 2, 20}, {0.9, 0.3, 0.08, 0.02}});
    c.hlines = {{0.05, "5 %"}, {0.01, "1 %"}, {0.001, "0.1 %"}};
    return c;
}

} // namespace

TEST_CASE("plot: size, values and data placement", "[unit][plot]") {
    for (bool lg : {true, false}) {
        Chart c = two_series();
        c.logx = c.logy = lg;
        c.width = 640, c.height = 420;
        Img im = draw(c);
        check_values(im);
        Frame f = frame_of(c);
        check_frame(f, c);
        for (size_t s = 0; s < c.series.size(); s++)
            for (size_t i = 0; i < c.series[s].x.size(); i++) {
                auto [px, py] = to_pixel(f, c.series[s].x[i], c.series[s].y[i]);
                REQUIRE((px >= f.left && px <= f.right && py >= f.top && py <= f.bottom));
                INFO("series " << s << " point " << i << " log " << lg);
                REQUIRE(colour_near(im, px, py, series_colour(s)));
            }
        // The corners of the plot area (away from the data and the legend) stay background.
        if (lg) {
            auto [qx, qy] = to_pixel(f, c.series[0].x[0], c.series[0].y[3]);
            REQUIRE(!colour_near(im, qx, qy, series_colour(0), 4));
        }
    }
}

TEST_CASE("plot: a requested size other than the default", "[unit][plot]") {
    Chart c = two_series();
    c.width = 300, c.height = 200;
    Img im = draw(c);
    check_values(im);
    check_frame(frame_of(c), c);
}

TEST_CASE("plot: distinct series colours", "[unit][plot]") {
    for (size_t i = 0; i < 8; i++)
        for (size_t j = i + 1; j < 8; j++) {
            auto a = series_colour(i), b = series_colour(j);
            REQUIRE(dist(a.data(), b) > 0.2);
        }
}

TEST_CASE("plot: non-positive, NaN and infinite points are skipped, leaving a gap", "[unit][plot]") {
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    Chart c;
    c.series.push_back({"a", {1, 2, 3, 4, 5, 6, 7, 8}, {10, 0, -1, 100, nan, 1000, inf, 10000}, false});
    c.series.push_back({"b", {-1, 0, nan, inf}, {1, 2, 3, 4}}); // nothing usable
    Img im = draw(c);
    check_values(im);
    Frame f = frame_of(c);
    check_frame(f, c);
    REQUIRE(f.x0 < 1);
    REQUIRE(f.x1 > 8);
    REQUIRE(f.y0 < 10);
    REQUIRE(f.y1 > 10000);
    auto col = series_colour(0);
    for (auto [x, y] : {std::pair{1.0, 10.0}, {4.0, 100.0}, {6.0, 1000.0}, {8.0, 10000.0}}) {
        auto [px, py] = to_pixel(f, x, y);
        REQUIRE(colour_near(im, px, py, col));
    }
    // No line from (1, 10) to (4, 100) or from (4, 100) to (6, 1000): the midpoints in pixels are empty.
    auto mid = [&](double xa, double ya, double xb, double yb) {
        auto [ax, ay] = to_pixel(f, xa, ya);
        auto [bx, by] = to_pixel(f, xb, yb);
        return std::pair{(ax + bx) / 2, (ay + by) / 2};
    };
    auto [m1x, m1y] = mid(1, 10, 4, 100);
    auto [m2x, m2y] = mid(4, 100, 6, 1000);
    REQUIRE(!colour_near(im, m1x, m1y, col, 3));
    REQUIRE(!colour_near(im, m2x, m2y, col, 3));

    // The same with the points usable (linear axes keep 0 and -1): then the lines are there.
    Chart d;
    d.logx = d.logy = false;
    d.series.push_back({"a", {1, 2, 3}, {0, -1, 5}, false});
    Img id = draw(d);
    Frame fd = frame_of(d);
    auto [ax, ay] = to_pixel(fd, 2, -1);
    auto [bx, by] = to_pixel(fd, 3, 5);
    REQUIRE(colour_near(id, (ax + bx) / 2, (ay + by) / 2, series_colour(0)));
}

TEST_CASE("plot: empty, single-point and constant charts", "[unit][plot]") {
    Chart empty;
    empty.title = "nothing";
    Img ie = draw(empty);
    check_values(ie);
    Frame fe = frame_of(empty);
    check_frame(fe, empty);
    int cx = (fe.left + fe.right) / 2, cy = (fe.top + fe.bottom) / 2;
    REQUIRE(dark_pixels(ie, cx - 60, cy - 15, cx + 60, cy + 15) > 20); // "no data"
    REQUIRE(dark_pixels(ie, fe.left - 1, fe.bottom - 2, fe.right + 1, fe.bottom + 1) > (fe.right - fe.left) / 2); // axis

    Chart nan_only;
    nan_only.series.push_back({"n", {1, 2}, {std::nan(""), -3}});
    nan_only.series.push_back({"e", {}, {}});
    Img in = draw(nan_only);
    check_values(in);
    Frame fn = frame_of(nan_only);
    check_frame(fn, nan_only);
    cx = (fn.left + fn.right) / 2, cy = (fn.top + fn.bottom) / 2;
    REQUIRE(dark_pixels(in, cx - 60, cy - 15, cx + 60, cy + 15) > 20);

    for (bool lg : {true, false}) {
        for (double v : {0.0, 1e-7, 3.0, 1e12}) {
            if (lg && v == 0) continue;
            Chart one;
            one.logx = one.logy = lg;
            one.series.push_back({"one", {v}, {v}, false});
            Img io = draw(one);
            check_values(io);
            Frame fo = frame_of(one);
            check_frame(fo, one);
            auto [px, py] = to_pixel(fo, v, v);
            INFO("log " << lg << " v " << v);
            REQUIRE(std::fabs(px - (fo.left + fo.right) / 2.0) < 2);
            REQUIRE(colour_near(io, px, py, series_colour(0)));
            // Data placed in the middle: "no data" is not drawn next to it.
            REQUIRE(dark_pixels(io, int(px) - 60, int(py) - 15, int(px) + 60, int(py) + 15) == 0);
        }
        Chart flat;
        flat.logx = flat.logy = lg;
        flat.series.push_back({"flat", {1, 2, 3}, {5, 5, 5}});
        check_values(draw(flat));
        check_frame(frame_of(flat), flat);
    }
}

TEST_CASE("plot: title and labels are drawn", "[unit][plot]") {
    Chart c = two_series();
    Img with = draw(c);
    Frame f = frame_of(c);
    int cx = (f.left + f.right) / 2;
    REQUIRE(dark_pixels(with, cx - 150, 0, cx + 150, f.top - 4) > 40);
    c.title.clear();
    Img without = draw(c);
    REQUIRE(dark_pixels(without, cx - 150, 0, cx + 150, frame_of(c).top - 12) == 0);
    // Tick labels left of the axis, the x label below.
    REQUIRE(dark_pixels(with, 0, f.top, f.left - 12, f.bottom) > 100);
    REQUIRE(dark_pixels(with, f.left, f.bottom + 40, f.right, c.height) > 30);
}

TEST_CASE("plot: demo image (ISF_PLOT_DEMO=path.png)", "[unit][plot]") {
    const char* path = std::getenv("ISF_PLOT_DEMO");
    if (!path || !*path) return;
    Chart c = two_series();
    c.series[0].x = {0.003, 0.01, 0.03, 0.1, 0.3, 1, 3, 10, 30};
    c.series[0].y = {0.6, 0.3, 0.12, 0.05, 0.018, 0.006, 0.002, 0.0007, 0.00025};
    c.series[1].markers = false;
    c.series[1].x.clear(), c.series[1].y.clear();
    for (int i = 0; i <= 60; i++) {
        double t = 0.005 * std::pow(10.0, i / 15.0);
        c.series[1].x.push_back(t), c.series[1].y.push_back(0.8 / (1 + 3 * std::sqrt(t)));
    }
    std::vector<float> px = render(c);
    REQUIRE(isf::write_image(path, c.width, c.height, 3, px.data()) == "");
}
