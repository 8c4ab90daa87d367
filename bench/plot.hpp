// Line charts for the benchmarks (error against time, ...), drawn into an RGB float image with no
// dependency: a built-in 5x7 bitmap font, distance-based anti-aliased lines.  Write the result with
// isf::write_image(path, width, height, 3, data.data()).
//
// Ranges come from the finite data (and the hlines), padded; on a log axis, values <= 0 are skipped,
// as are NaN, infinities and magnitudes above 1e300.  A skipped point breaks the line (a gap).
// Text is ASCII; any other character is drawn as '?'.
#pragma once
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace isf::plot {

struct Series {
    std::string name;
    std::vector<double> x, y; // points (x[i], y[i]), i < min(x.size(), y.size()), joined in order
    bool markers = true;      // a marker at each point (circle, square, diamond, by series)
};

struct Chart {
    std::string title, xlabel, ylabel;
    bool logx = true, logy = true;
    int width = 900, height = 560;
    std::vector<Series> series;
    // Horizontal reference lines (e.g. the 5 %, 1 %, 0.1 % error thresholds): dashed, labelled at the
    // right end; they are included in the y range.
    std::vector<std::pair<double, std::string>> hlines;
};

// Renders the chart; returns width*height*3 floats in [0, 1], row 0 at the top.  Sizes are clamped to
// [64, 8192]; the text is drawn at scale 2 when the image is at least 400 pixels high and wide.
std::vector<float> render(const Chart& c);

// Where the data goes: x0..x1 and y0..y1 are the axis ranges in data units (positive on a log axis);
// the plot area spans the pixel columns left..right and rows top..bottom (inclusive), x0 at left,
// y0 at bottom.
struct Frame {
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
    int left = 0, right = 0, top = 0, bottom = 0;
    bool logx = false, logy = false;
};
Frame frame_of(const Chart& c);

// The pixel coordinates (column, row; pixel centres at integers) of a data point.
std::pair<double, double> to_pixel(const Frame& f, double x, double y);

// The colour of series i (distinct for the first 10, then repeating).
std::array<float, 3> series_colour(size_t i);

} // namespace isf::plot
