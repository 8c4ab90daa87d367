#include "live.hpp"

#include "image_io.hpp"
#include "scene_render.hpp"
#include "window.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace isf::cli {

bool parse_aov(const std::string& s, Aov& out) {
    if (s == "shade" || s == "rgb" || s == "image") out = Aov::Shade;
    else if (s == "depth") out = Aov::Depth;
    else if (s == "normal") out = Aov::Normal;
    else if (s == "variance") out = Aov::Variance;
    else return false;
    return true;
}

const char* aov_name(Aov a) {
    switch (a) {
    case Aov::Shade: return "shade";
    case Aov::Depth: return "depth";
    case Aov::Normal: return "normal";
    case Aov::Variance: return "variance";
    }
    return "shade";
}

std::shared_ptr<Compiled> compile_kernels(std::unique_ptr<FrontendResult> fr, Jit& jit, std::string& err) {
    auto c = std::make_shared<Compiled>();
    JitOptions jo;
    jo.plain_raa = false; // (a pruned render never calls them: JitOptions::plain_raa)
    jo.fast_point = true; // (the first image sooner after an edit: JitOptions::fast_point)
    if (!jit.compile(fr->graph, c->k, err, nullptr, jo)) return nullptr;
    c->jit = &jit;
    c->fr = std::move(fr);
    return c;
}

namespace {
using V3 = std::array<double, 3>;
V3 sub(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 add(V3 a, V3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 mul(V3 a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double norm(V3 a) { return std::sqrt(dot(a, a)); }
// v turned by angle (radians) about the unit axis k (Rodrigues)
V3 rotate(V3 v, V3 k, double angle) {
    double c = std::cos(angle), s = std::sin(angle);
    return add(add(mul(v, c), mul(cross(k, v), s)), mul(k, dot(k, v) * (1 - c)));
}
} // namespace

void orbit(Scene& sc, double az_deg, double el_deg) {
    const double deg = M_PI / 180;
    V3 d = sub(sc.eye, sc.target), u = sc.up;
    double r = norm(d), un = norm(u);
    if (!(r > 0) || !(un > 0)) return;
    u = mul(u, 1 / un);
    d = rotate(d, u, az_deg * deg);
    V3 k = cross(d, u); // turning d about d x u moves it towards u
    double kn = norm(k);
    if (kn > 0 && el_deg != 0) {
        double theta = std::acos(std::clamp(dot(d, u) / r, -1.0, 1.0));
        double to = std::clamp(theta - el_deg * deg, 1 * deg, 179 * deg);
        d = rotate(d, mul(k, 1 / kn), theta - to);
    }
    sc.eye = add(sc.target, d);
}

void zoom(Scene& sc, double factor) {
    if (!(factor > 0) || !std::isfinite(factor)) return;
    sc.eye = add(sc.target, mul(sub(sc.eye, sc.target), 1 / factor));
}

std::mutex& output_mutex() {
    static std::mutex mu;
    return mu;
}

namespace {

uint8_t to8(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return uint8_t(std::lround(255 * v)); // as the image files store it
}

} // namespace

std::string terminal_frame(const std::vector<float>& rgb, int w, int h, int cols, int rows, const std::string& status) {
    int tw = std::max(1, std::min(cols, w));
    int th = std::max(1, int(std::lround(double(h) * tw / w)));
    if (rows > 0 && th > 2 * rows) { // too tall: fit the height instead
        th = 2 * rows;
        tw = std::max(1, std::min(tw, int(std::lround(double(w) * th / h))));
    }
    std::string s = "\x1b[H";
    char buf[64];
    auto px = [&](int x, int y, int c) {
        int sx = std::min(w - 1, int((x + 0.5) * w / tw)), sy = std::min(h - 1, int((y + 0.5) * h / th));
        return to8(rgb[3 * (size_t(sy) * w + sx) + c]);
    };
    for (int y = 0; y < th; y += 2) {
        for (int x = 0; x < tw; x++) {
            std::snprintf(buf, sizeof buf, "\x1b[38;2;%d;%d;%dm", px(x, y, 0), px(x, y, 1), px(x, y, 2));
            s += buf;
            if (y + 1 < th) {
                std::snprintf(buf, sizeof buf, "\x1b[48;2;%d;%d;%dm", px(x, y + 1, 0), px(x, y + 1, 1), px(x, y + 1, 2));
                s += buf;
            } else {
                s += "\x1b[49m";
            }
            s += "\xe2\x96\x80"; // U+2580 UPPER HALF BLOCK
        }
        s += "\x1b[0m\x1b[K\n";
    }
    s += status + "\x1b[K\n";
    return s;
}

void LiveView::Buffers::alloc(int w, int h) {
    size_t n = size_t(w) * h;
    rgb.assign(3 * n, 0);
    depth.assign(n, 0);
    normal.assign(3 * n, 0);
    variance.assign(n, 0);
    coverage.assign(n, 0);
}

isf_image LiveView::Buffers::image() { return {rgb.data(), depth.data(), normal.data(), variance.data(), coverage.data()}; }

LiveView::LiveView(LiveOutputs out, double refresh_ms) : out_(std::move(out)), refresh_ms_(refresh_ms) {}

LiveView::~LiveView() { stop(); }

void LiveView::stop() {
    if (r_) isf_renderer_cancel(r_);
    isf_refiner_join(refiner_);
    refiner_ = nullptr;
    isf_display_stop(display_);
    display_ = nullptr;
    isf_renderer_destroy(r_);
    r_ = nullptr;
}

bool LiveView::start(std::shared_ptr<Compiled> c, const Scene& scene, const std::vector<double>& params, std::string& err) {
    auto t0 = std::chrono::steady_clock::now();
    // through the C API, as an embedding program renders (scene_render.hpp)
    isf_render_options ro;
    isf_render_options_default(&ro);
    ro.lod = lod_;
    isf_renderer* r = api_renderer(c->k, c->fr->graph, params, scene_c(scene), &ro, err);
    if (!r) return false;
    stop();
    r_ = r;
    c_ = std::move(c);
    const isf_camera* cam = isf_renderer_camera(r_);
    // the coarse estimate at once: a few iterations, shown before the threads start
    isf_renderer_step(r_, 64, 0);
    isf_stats st;
    isf_renderer_stats(r_, &st);
    {
        std::lock_guard<std::mutex> lock(mu_);
        w_ = cam->width, h_ = cam->height;
        snap_.alloc(w_, h_);
        shown_.alloc(w_, h_);
        isf_image img = shown_.image();
        isf_renderer_snapshot(r_, &img);
        last_ = st;
        done_reported_ = false;
        present(st);
    }
    first_frame_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!st.done) refiner_ = isf_refiner_start(r_);
    isf_image snap = snap_.image();
    display_ = isf_display_start(r_, 1000.0 / refresh_ms_, &snap, frame_cb, this);
    if ((!st.done && !refiner_) || !display_) {
        err = "cannot start the preview's threads";
        stop();
        return false;
    }
    return true;
}

void LiveView::frame_cb(void* user, const isf_image* img, const isf_stats* st) {
    auto* v = static_cast<LiveView*>(user);
    if (st->cancelled) return; // a restart: the next render's first frame follows
    std::lock_guard<std::mutex> lock(v->mu_);
    v->shown_.rgb = v->snap_.rgb, v->shown_.depth = v->snap_.depth, v->shown_.normal = v->snap_.normal;
    v->shown_.variance = v->snap_.variance, v->shown_.coverage = v->snap_.coverage;
    v->last_ = *st;
    v->present(*st);
}

void LiveView::present(const isf_stats& st) {
    std::vector<float> conv;
    const std::vector<float>* rgb = &shown_.rgb;
    size_t n = size_t(w_) * h_;
    if (aov_ != Aov::Shade) {
        int channels = 1;
        const std::vector<float>& src = aov_ == Aov::Depth ? shown_.depth : aov_ == Aov::Normal ? shown_.normal : shown_.variance;
        std::vector<float> v = aov_for_display(aov_name(aov_), n, src.data(), shown_.coverage.data(), channels);
        if (channels == 3) {
            conv = std::move(v);
        } else {
            conv.resize(3 * n);
            for (size_t p = 0; p < n; p++) conv[3 * p] = conv[3 * p + 1] = conv[3 * p + 2] = v[p];
        }
        rgb = &conv;
    }
    char status[512];
    std::snprintf(status, sizeof status, "%s: %s, %llu iterations, top <f> %.3g, %.2f s%s", out_.label.c_str(), aov_name(aov_),
                  (unsigned long long)st.iterations, st.top_variance, st.seconds, st.done ? ", done" : "");
    if (!out_.file.empty() && failure_.empty()) {
        std::string e = write_image(out_.file, w_, h_, 3, rgb->data());
        if (!e.empty()) failure_ = e;
    }
    if (out_.window) {
        out_.window->show(rgb->data(), w_, h_);
        out_.window->set_title(status);
    }
    if (out_.terminal) {
        std::string f = terminal_frame(*rgb, w_, h_, out_.cols, out_.rows, status);
        if (out_.keep_cursor) f = "\x1b" "7" + f + "\x1b" "8";
        std::lock_guard<std::mutex> lock(output_mutex());
        std::fputs(f.c_str(), stdout);
        std::fflush(stdout);
    }
    if (st.done && !done_reported_) {
        done_reported_ = true;
        if (out_.on_done) out_.on_done(st);
    }
}

void LiveView::set_aov(Aov a) {
    std::lock_guard<std::mutex> lock(mu_);
    aov_ = a;
    if (w_ > 0) {
        bool reported = done_reported_;
        done_reported_ = true; // a redraw, not a new completion
        present(last_);
        done_reported_ = reported;
    }
}

Aov LiveView::aov() const {
    std::lock_guard<std::mutex> lock(mu_);
    return aov_;
}

void LiveView::set_window(Window* w) {
    std::lock_guard<std::mutex> lock(mu_);
    out_.window = w;
}

isf_stats LiveView::stats() {
    isf_stats st{};
    if (r_) isf_renderer_stats(r_, &st);
    return st;
}

std::string LiveView::failure() {
    std::lock_guard<std::mutex> lock(mu_);
    return failure_;
}

} // namespace isf::cli
