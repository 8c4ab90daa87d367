// Line charts into an RGB float image: see plot.hpp.
#include "plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <tuple>

namespace isf::plot {
namespace {

// 5x7 glyphs for ASCII 32..126, one byte per row (top row first), bit 4 the leftmost column.
// g, p, q and y are drawn one row lower (their descender takes an eighth row).
const uint8_t kFont[95][7] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}, {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}, // space !
    {0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00}, {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}, // " #
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04}, {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}, // $ %
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D}, {0x04, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00}, // & '
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}, {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}, // ( )
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}, {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}, // * +
    {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}, {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}, // , -
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}, {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}, // . /
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}, // 0 1
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}, // 2 3
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}, // 4 5
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, // 6 7
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}, // 8 9
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}, {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}, // : ;
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}, {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}, // < =
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}, {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}, // > ?
    {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E}, {0x0E, 0x11, 0x11, 0x11, 0x1F, 0x11, 0x11}, // @ A
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}, {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}, // B C
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}, {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}, // D E
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}, {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}, // F G
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, // H I
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}, {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}, // J K
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}, {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}, // L M
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}, {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, // N O
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}, {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}, // P Q
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}, {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}, // R S
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, // T U
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}, {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}, // V W
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}, {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}, // X Y
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}, {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}, // Z [
    {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00}, {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}, // \ ]
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}, // ^ _
    {0x08, 0x04, 0x00, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}, // ` a
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}, {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}, // b c
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}, {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}, // d e
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}, {0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x0E}, // f g
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}, {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}, // h i
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}, {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}, // j k
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}, // l m
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}, {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}, // n o
    {0x00, 0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10}, {0x00, 0x0F, 0x11, 0x11, 0x0F, 0x01, 0x01}, // p q
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}, {0x00, 0x00, 0x0F, 0x10, 0x0E, 0x01, 0x1E}, // r s
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}, {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}, // t u
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}, {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}, // v w
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}, {0x00, 0x11, 0x11, 0x11, 0x0F, 0x01, 0x0E}, // x y
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}, {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02}, // z {
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08}, // | }
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00},                                             // ~
};

using RGB = std::array<float, 3>;
const RGB kBlack{0, 0, 0}, kText{0.1f, 0.1f, 0.1f}, kGrid{0.88f, 0.88f, 0.88f}, kRef{0.35f, 0.35f, 0.35f};

struct Canvas {
    int w, h;
    std::vector<float> px;
    Canvas(int w_, int h_) : w(w_), h(h_), px(size_t(w_) * h_ * 3, 1.0f) {}
    void blend(int x, int y, const RGB& c, float a) {
        if (x < 0 || y < 0 || x >= w || y >= h || !(a > 0)) return;
        a = std::min(a, 1.0f);
        float* p = &px[(size_t(y) * w + x) * 3];
        for (int k = 0; k < 3; k++) p[k] += (c[k] - p[k]) * a;
    }
    void fill(int x0, int y0, int x1, int y1, const RGB& c, float a = 1) { // [x0, x1) x [y0, y1)
        for (int y = std::max(y0, 0); y < std::min(y1, h); y++)
            for (int x = std::max(x0, 0); x < std::min(x1, w); x++) blend(x, y, c, a);
    }
};

// ---- Text ----
std::vector<int> glyphs(const std::string& s) { // indices into kFont; one '?' per non-ASCII code point
    std::vector<int> g;
    for (unsigned char ch : s) {
        if (ch >= 32 && ch <= 126) g.push_back(ch - 32);
        else if (ch < 0x80 || ch >= 0xC0) g.push_back('?' - 32); // not a UTF-8 continuation byte
    }
    return g;
}
int text_width(const std::string& s, int scale) {
    size_t n = glyphs(s).size();
    return n ? int(n) * 6 * scale - scale : 0;
}
// Top-left corner at (x, y); vertical text reads upwards, (x, y) then being its bottom-left corner.
void draw_text(Canvas& cv, int x, int y, const std::string& s, int scale, const RGB& c, bool vertical = false) {
    std::vector<int> g = glyphs(s);
    for (size_t i = 0; i < g.size(); i++) {
        int drop = (g[i] == 'g' - 32 || g[i] == 'p' - 32 || g[i] == 'q' - 32 || g[i] == 'y' - 32) ? 1 : 0;
        for (int row = 0; row < 7; row++)
            for (int col = 0; col < 5; col++) {
                if (!(kFont[g[i]][row] & (0x10 >> col))) continue;
                int u = (int(i) * 6 + col) * scale, v = (row + drop) * scale;
                for (int sy = 0; sy < scale; sy++)
                    for (int sx = 0; sx < scale; sx++) {
                        if (vertical) cv.blend(x + v + sy, y - u - sx, c, 1);
                        else cv.blend(x + u + sx, y + v + sy, c, 1);
                    }
            }
    }
}

// ---- Anti-aliased shapes: a series' coverage is accumulated (max), then composited once ----
struct Coverage {
    int w, h, cx0, cy0, cx1, cy1; // clip rectangle, inclusive
    std::vector<float> a;
    Coverage(int w_, int h_, int x0, int y0, int x1, int y1)
        : w(w_), h(h_), cx0(std::max(x0, 0)), cy0(std::max(y0, 0)), cx1(std::min(x1, w_ - 1)),
          cy1(std::min(y1, h_ - 1)), a(size_t(w_) * h_, 0.0f) {}
    // Calls f(x, y) -> coverage for the pixels of [x0, x1] x [y0, y1] inside the clip rectangle.
    template <class F> void shape(double x0, double y0, double x1, double y1, F f) {
        int ix0 = std::max(cx0, int(std::floor(x0))), ix1 = std::min(cx1, int(std::ceil(x1)));
        int iy0 = std::max(cy0, int(std::floor(y0))), iy1 = std::min(cy1, int(std::ceil(y1)));
        for (int y = iy0; y <= iy1; y++)
            for (int x = ix0; x <= ix1; x++) {
                float v = float(std::clamp(f(double(x), double(y)), 0.0, 1.0));
                float& p = a[size_t(y) * w + x];
                p = std::max(p, v);
            }
    }
    void segment(double ax, double ay, double bx, double by, double width) {
        double r = width / 2, dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
        shape(std::min(ax, bx) - r - 1, std::min(ay, by) - r - 1, std::max(ax, bx) + r + 1, std::max(ay, by) + r + 1,
              [&](double x, double y) {
                  double t = len2 > 0 ? std::clamp(((x - ax) * dx + (y - ay) * dy) / len2, 0.0, 1.0) : 0.0;
                  return r + 0.5 - std::hypot(x - ax - t * dx, y - ay - t * dy);
              });
    }
    void marker(double cx, double cy, double r, int kind) { // 0 circle, 1 square, 2 diamond
        shape(cx - r - 1, cy - r - 1, cx + r + 1, cy + r + 1, [&](double x, double y) {
            double dx = std::fabs(x - cx), dy = std::fabs(y - cy);
            double d = kind == 0 ? std::hypot(dx, dy) : kind == 1 ? std::max(dx, dy) / 0.85 : (dx + dy) / 1.3;
            return r + 0.5 - d;
        });
    }
    // Composites onto the canvas in colour c and clears; marks the covered pixels in `used`.
    void composite(Canvas& cv, const RGB& c, std::vector<uint8_t>& used) {
        for (int y = cy0; y <= cy1; y++)
            for (int x = cx0; x <= cx1; x++) {
                float& p = a[size_t(y) * w + x];
                if (p > 0) cv.blend(x, y, c, p), used[size_t(y) * w + x] = 1, p = 0;
            }
    }
};

// ---- Axes ----
bool usable(bool log, double v) { return std::isfinite(v) && std::fabs(v) <= 1e300 && (!log || v >= 1e-300); }
double tf(bool log, double v) { return log ? std::log10(v) : v; }
double untf(bool log, double t) { return log ? std::pow(10.0, t) : t; }

// The padded range [lo, hi] (in log10 units on a log axis) of the values vs.
std::pair<double, double> axis_range(bool log, const std::vector<double>& vs) {
    if (vs.empty()) return log ? std::pair{-1.0, 1.0} : std::pair{0.0, 1.0};
    auto [mn, mx] = std::minmax_element(vs.begin(), vs.end());
    double lo = *mn, hi = *mx, mid = lo / 2 + hi / 2;
    double minspan = log ? 0.5 : (lo == hi ? (mid != 0 ? std::fabs(mid) * 0.2 : 2.0) : std::fabs(mid) * 1e-9);
    if (hi - lo < minspan) lo = mid - minspan / 2, hi = mid + minspan / 2;
    double pad = (hi - lo) * 0.05;
    lo -= pad, hi += pad;
    if (log) lo = std::max(lo, -305.0), hi = std::min(hi, 305.0);
    return {lo, hi};
}

std::string trim_exponent(std::string s) { // 1.5e+07 -> 1.5e7, 2e-05 -> 2e-5
    size_t e = s.find('e');
    if (e == std::string::npos) return s;
    std::string m = s.substr(0, e), x = s.substr(e + 1);
    bool neg = !x.empty() && x[0] == '-';
    if (!x.empty() && (x[0] == '+' || x[0] == '-')) x.erase(0, 1);
    while (x.size() > 1 && x[0] == '0') x.erase(0, 1);
    return m + "e" + (neg ? "-" : "") + x;
}
std::string log_label(int mant, int k) { // mant * 10^k
    char b[48];
    if (k >= -2 && k <= 3) std::snprintf(b, sizeof b, "%.*f", std::max(0, -k), mant * std::pow(10.0, k));
    else std::snprintf(b, sizeof b, "%de%d", mant, k);
    return b;
}
std::string lin_label(double v, double step, double maxabs) {
    char b[48];
    if (std::fabs(v) < step * 1e-6) return "0";
    int e = int(std::floor(std::log10(step) + 1e-9));
    if (maxabs >= 1e6 || e < -5) {
        int digits = std::clamp(int(std::floor(std::log10(maxabs))) - e + 1, 1, 15);
        std::snprintf(b, sizeof b, "%.*g", digits, v);
        return trim_exponent(b);
    }
    std::snprintf(b, sizeof b, "%.*f", std::max(0, -e), v);
    return b;
}

struct Tick {
    double t; // transformed coordinate
    std::string label; // "" for a minor tick
};

// Ticks for [lo, hi] over `pixels` pixels, labels at least `gap` pixels apart; `extent` gives a label's
// size along the axis.
template <class Extent> std::vector<Tick> make_ticks(bool log, double lo, double hi, double pixels, double gap, Extent extent) {
    double ppu = pixels / (hi - lo);
    auto fits = [&](const std::vector<Tick>& ts) {
        const Tick* prev = nullptr;
        for (const Tick& t : ts) {
            if (t.label.empty()) continue;
            if (prev && (t.t - prev->t) * ppu < (extent(t.label) + extent(prev->label)) / 2.0 + gap) return false;
            prev = &t;
        }
        return true;
    };
    std::vector<Tick> ts;
    if (log) {
        int k0 = int(std::ceil(lo - 1e-9)), k1 = int(std::floor(hi + 1e-9));
        // Few decades: label every mantissa, else 1, 2 and 5 times powers of ten, the others minor.
        for (int pass = 0; pass < 3 && k1 - k0 < 2; pass++) {
            ts.clear();
            int labels = 0;
            for (int k = k0 - 1; k <= k1; k++)
                for (int m = 1; m <= 9; m++) {
                    double t = k + std::log10(double(m));
                    bool lab = pass == 0 || m == 1 || m == 2 || m == 5;
                    if (t >= lo && t <= hi) ts.push_back({t, lab ? log_label(m, k) : ""}), labels += lab;
                }
            if (fits(ts) && (labels >= 2 || pass == 2)) return ts;
        }
        for (int n : {1, 2, 3, 5, 10, 20, 50, 100, 200}) {
            ts.clear();
            for (int k = k0; k <= k1; k++) {
                if (k % n == 0) ts.push_back({double(k), log_label(1, k)});
                else if (ppu >= 4) ts.push_back({double(k), ""});
                if (n == 1 && ppu >= 30)
                    for (int m = 2; m <= 9; m++)
                        if (k + std::log10(double(m)) <= hi) ts.push_back({k + std::log10(double(m)), ""});
            }
            if (n == 1 && ppu >= 30) // mantissas below the first decade
                for (int m = 2; m <= 9; m++)
                    if (k0 - 1 + std::log10(double(m)) >= lo) ts.push_back({k0 - 1 + std::log10(double(m)), ""});
            std::sort(ts.begin(), ts.end(), [](const Tick& a, const Tick& b) { return a.t < b.t; });
            if (fits(ts)) break;
        }
        return ts;
    }
    double maxabs = std::max(std::fabs(lo), std::fabs(hi));
    double base = std::pow(10.0, std::floor(std::log10((hi - lo) / 50)));
    for (int i = 0; i < 40; i++) {
        double step = base * (i % 3 == 0 ? 1 : i % 3 == 1 ? 2 : 5) * std::pow(10.0, i / 3); // 1, 2, 5, 10, ...
        ts.clear();
        double n0 = std::ceil(lo / step - 1e-9), n1 = std::floor(hi / step + 1e-9);
        if (n1 - n0 > 60) continue;
        for (double n = n0; n <= n1; n++) ts.push_back({n * step, lin_label(n * step, step, maxabs)});
        if (fits(ts)) break;
    }
    return ts;
}

struct Layout {
    Frame f;
    int scale;
    double xlo, xhi, ylo, yhi;
    std::vector<Tick> xt, yt;
    bool has_data = false;
};

Layout layout(const Chart& c) {
    Layout L;
    int w = std::clamp(c.width, 64, 8192), h = std::clamp(c.height, 64, 8192);
    int s = L.scale = (w >= 400 && h >= 400) ? 2 : 1;
    std::vector<double> xs, ys;
    for (const Series& se : c.series)
        for (size_t i = 0; i < std::min(se.x.size(), se.y.size()); i++)
            if (usable(c.logx, se.x[i]) && usable(c.logy, se.y[i]))
                xs.push_back(tf(c.logx, se.x[i])), ys.push_back(tf(c.logy, se.y[i]));
    L.has_data = !xs.empty();
    for (const auto& hl : c.hlines)
        if (usable(c.logy, hl.first)) ys.push_back(tf(c.logy, hl.first));
    std::tie(L.xlo, L.xhi) = axis_range(c.logx, xs);
    std::tie(L.ylo, L.yhi) = axis_range(c.logy, ys);

    int gh = 7 * s, lh = 8 * s, pad = 8 * s, tick = 5 * s;
    Frame& f = L.f;
    f.logx = c.logx, f.logy = c.logy;
    f.top = pad + (c.title.empty() ? gh / 2 : 16 + pad);
    f.bottom = h - 1 - (tick + 3 * s + gh + (c.xlabel.empty() ? 0 : pad + lh) + pad);
    f.bottom = std::max(f.bottom, f.top + 8);
    L.yt = make_ticks(c.logy, L.ylo, L.yhi, f.bottom - f.top, 2.0 * gh, [&](const std::string&) { return gh; });
    int yw = 0;
    for (const Tick& t : L.yt) yw = std::max(yw, text_width(t.label, s));
    f.left = pad + (c.ylabel.empty() ? 0 : lh + pad) + yw + 3 * s + tick;
    f.right = std::max(w - 1 - (pad + 3 * 6 * s), f.left + 8);
    L.xt = make_ticks(c.logx, L.xlo, L.xhi, f.right - f.left, 3.0 * 6 * s,
                      [&](const std::string& l) { return text_width(l, s); });
    f.x0 = untf(c.logx, L.xlo), f.x1 = untf(c.logx, L.xhi);
    f.y0 = untf(c.logy, L.ylo), f.y1 = untf(c.logy, L.yhi);
    return L;
}

double px_of(const Layout& L, double t) { return L.f.left + (t - L.xlo) / (L.xhi - L.xlo) * (L.f.right - L.f.left); }
double py_of(const Layout& L, double t) { return L.f.bottom - (t - L.ylo) / (L.yhi - L.ylo) * (L.f.bottom - L.f.top); }

} // namespace

std::array<float, 3> series_colour(size_t i) {
    static const RGB pal[10] = {{0.122f, 0.467f, 0.706f}, {1.000f, 0.498f, 0.055f}, {0.173f, 0.627f, 0.173f},
                                {0.839f, 0.153f, 0.157f}, {0.580f, 0.404f, 0.741f}, {0.549f, 0.337f, 0.294f},
                                {0.890f, 0.467f, 0.761f}, {0.090f, 0.745f, 0.812f}, {0.737f, 0.741f, 0.133f},
                                {0.498f, 0.498f, 0.498f}};
    return pal[i % 10];
}

Frame frame_of(const Chart& c) { return layout(c).f; }

std::pair<double, double> to_pixel(const Frame& f, double x, double y) {
    double tx0 = tf(f.logx, f.x0), tx1 = tf(f.logx, f.x1), ty0 = tf(f.logy, f.y0), ty1 = tf(f.logy, f.y1);
    return {f.left + (tf(f.logx, x) - tx0) / (tx1 - tx0) * (f.right - f.left),
            f.bottom - (tf(f.logy, y) - ty0) / (ty1 - ty0) * (f.bottom - f.top)};
}

std::vector<float> render(const Chart& c) {
    const Layout L = layout(c);
    const Frame& f = L.f;
    const int s = L.scale, gh = 7 * s, lh = 8 * s, pad = 8 * s, tick = 5 * s;
    Canvas cv(std::clamp(c.width, 64, 8192), std::clamp(c.height, 64, 8192));
    Coverage cov(cv.w, cv.h, f.left, f.top, f.right, f.bottom);
    std::vector<uint8_t> used(size_t(cv.w) * cv.h, 0);

    // Grid at the labelled ticks.
    for (const Tick& t : L.xt)
        if (!t.label.empty()) cv.fill(int(std::lround(px_of(L, t.t))), f.top, int(std::lround(px_of(L, t.t))) + 1, f.bottom, kGrid);
    for (const Tick& t : L.yt)
        if (!t.label.empty()) cv.fill(f.left, int(std::lround(py_of(L, t.t))), f.right, int(std::lround(py_of(L, t.t))) + 1, kGrid);

    // Reference lines, dashed, labelled above their right end (below, near the top).
    for (const auto& [v, label] : c.hlines) {
        if (!usable(c.logy, v)) continue;
        double y = py_of(L, tf(c.logy, v)), dash = 8 * s, gap = 5 * s;
        for (double x = f.left; x < f.right; x += dash + gap) cov.segment(x, y, std::min(x + dash, double(f.right)), y, 0.75 * s + 0.5);
        cov.composite(cv, kRef, used);
    }

    // Series: runs of usable points joined by lines; a skipped point ends a run.
    const double lw = s == 1 ? 2.0 : 3.0, mr = s == 1 ? 3.0 : 4.5;
    for (size_t si = 0; si < c.series.size(); si++) {
        const Series& se = c.series[si];
        size_t n = std::min(se.x.size(), se.y.size());
        std::vector<std::pair<double, double>> run;
        auto flush = [&] {
            for (size_t i = 1; i < run.size(); i++) cov.segment(run[i - 1].first, run[i - 1].second, run[i].first, run[i].second, lw);
            if (run.size() == 1 && !se.markers) cov.marker(run[0].first, run[0].second, lw, 0);
            if (se.markers)
                for (auto& p : run) cov.marker(p.first, p.second, mr, int(si % 3));
            run.clear();
        };
        for (size_t i = 0; i < n; i++) {
            if (usable(c.logx, se.x[i]) && usable(c.logy, se.y[i]))
                run.push_back({px_of(L, tf(c.logx, se.x[i])), py_of(L, tf(c.logy, se.y[i]))});
            else flush();
        }
        flush();
        cov.composite(cv, series_colour(si), used);
    }

    // The reference lines' labels, above their right end (below, near the top), over the series.
    for (const auto& [v, label] : c.hlines) {
        if (!usable(c.logy, v) || label.empty()) continue;
        double y = py_of(L, tf(c.logy, v));
        int tw = text_width(label, s), tx = f.right - 4 * s - tw, ty = int(std::lround(y)) - 3 * s - gh;
        if (ty < f.top + 2 * s) ty = int(std::lround(y)) + 3 * s + 1;
        cv.fill(tx - s, ty - s, tx + tw + s, ty + lh, {1, 1, 1}, 0.8f);
        draw_text(cv, tx, ty, label, s, kRef);
        for (int yy = std::max(ty, 0); yy < std::min(ty + lh, cv.h); yy++)
            for (int xx = std::max(tx, 0); xx < std::min(tx + tw, cv.w); xx++) used[size_t(yy) * cv.w + xx] = 1;
    }

    // Frame, ticks and tick labels.
    cv.fill(f.left - s + 1, f.top - s + 1, f.right + s, f.top + 1, kBlack);
    cv.fill(f.left - s + 1, f.bottom, f.right + s, f.bottom + s, kBlack);
    cv.fill(f.left - s + 1, f.top, f.left + 1, f.bottom + s, kBlack);
    cv.fill(f.right, f.top, f.right + s, f.bottom + s, kBlack);
    for (const Tick& t : L.xt) {
        int x = int(std::lround(px_of(L, t.t))), len = t.label.empty() ? tick * 3 / 5 : tick;
        cv.fill(x, f.bottom + s, x + 1, f.bottom + s + len, kBlack);
        if (t.label.empty()) continue;
        int tw = text_width(t.label, s);
        draw_text(cv, std::clamp(x - tw / 2, 0, cv.w - tw), f.bottom + s + tick + 2 * s, t.label, s, kText);
    }
    for (const Tick& t : L.yt) {
        int y = int(std::lround(py_of(L, t.t))), len = t.label.empty() ? tick * 3 / 5 : tick;
        cv.fill(f.left - s + 1 - len, y, f.left - s + 1, y + 1, kBlack);
        if (!t.label.empty())
            draw_text(cv, f.left - s + 1 - tick - 2 * s - text_width(t.label, s), std::max(y - gh / 2, 0), t.label, s, kText);
    }

    // Title (bold), axis labels.
    auto centred = [&](const std::string& t, int centre, int scale) {
        return std::clamp(centre - text_width(t, scale) / 2, 0, std::max(0, cv.w - text_width(t, scale)));
    };
    int cx = (f.left + f.right) / 2, cy = (f.top + f.bottom) / 2;
    if (!c.title.empty()) {
        int tx = centred(c.title, cx, 2);
        draw_text(cv, tx, pad, c.title, 2, kBlack);
        draw_text(cv, tx + 1, pad, c.title, 2, kBlack);
    }
    if (!c.xlabel.empty()) draw_text(cv, centred(c.xlabel, cx, s), f.bottom + s + tick + 3 * s + gh + pad, c.xlabel, s, kText);
    if (!c.ylabel.empty())
        draw_text(cv, pad, std::min(cv.h - 1, cy + text_width(c.ylabel, s) / 2), c.ylabel, s, kText, true);

    if (!L.has_data) {
        draw_text(cv, cx - text_width("no data", s) / 2, cy - gh / 2, "no data", s, kText);
        return std::move(cv.px);
    }

    // Legend: in the corner of the plot area with the fewest drawn pixels.
    int tw = 0, sample = 12 * s + 2 * int(mr), rowh = lh + 4 * s;
    for (const Series& se : c.series) tw = std::max(tw, text_width(se.name, s));
    if (tw == 0) return std::move(cv.px); // no names: no legend
    int lw_box = pad + sample + pad + tw + pad, lh_box = pad / 2 + int(c.series.size()) * rowh + pad / 2;
    int inset = 6 * s, best = -1;
    long best_count = 0;
    int lx = 0, ly = 0;
    const int corners[4][2] = {{1, 0}, {0, 1}, {1, 1}, {0, 0}}; // top-right, bottom-left, bottom-right, top-left
    for (int k = 0; k < 4; k++) {
        int x0 = corners[k][0] ? f.right - inset - lw_box : f.left + inset;
        int y0 = corners[k][1] ? f.bottom - inset - lh_box : f.top + inset;
        long count = 0;
        for (int y = std::max(y0, 0); y < std::min(y0 + lh_box, cv.h); y++)
            for (int x = std::max(x0, 0); x < std::min(x0 + lw_box, cv.w); x++) count += used[size_t(y) * cv.w + x];
        if (best < 0 || count < best_count) best = k, best_count = count, lx = x0, ly = y0;
    }
    cv.fill(lx, ly, lx + lw_box, ly + lh_box, {1, 1, 1}, 0.85f);
    const RGB border{0.6f, 0.6f, 0.6f};
    cv.fill(lx, ly, lx + lw_box, ly + 1, border), cv.fill(lx, ly + lh_box - 1, lx + lw_box, ly + lh_box, border);
    cv.fill(lx, ly, lx + 1, ly + lh_box, border), cv.fill(lx + lw_box - 1, ly, lx + lw_box, ly + lh_box, border);
    Coverage lcov(cv.w, cv.h, lx, ly, lx + lw_box - 1, ly + lh_box - 1);
    for (size_t si = 0; si < c.series.size(); si++) {
        int ry = ly + pad / 2 + int(si) * rowh, mid = ry + rowh / 2;
        lcov.segment(lx + pad, mid, lx + pad + sample, mid, lw);
        if (c.series[si].markers) lcov.marker(lx + pad + sample / 2.0, mid, mr, int(si % 3));
        lcov.composite(cv, series_colour(si), used);
        draw_text(cv, lx + 2 * pad + sample, mid - gh / 2, c.series[si].name, s, kText);
    }
    return std::move(cv.px);
}

} // namespace isf::plot
