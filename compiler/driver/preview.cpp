// isfc preview: a live view for editing in one's own editor.  The file is compiled and rendered
// progressively; the current estimate is shown every --refresh milliseconds while the refiner runs
// (in the terminal, as 24-bit colour half blocks, and/or rewritten into --preview-file), so the coarse
// image appears at once and sharpens.  The file is watched (its modification time, size and inode
// every 20 ms, then its text): on every change it is recompiled and the render restarts; an edit with errors prints them and keeps the last good surface and its image.
// Ctrl-C (or SIGTERM) ends it, after a last frame.
#include "cli.hpp"
#include "image_io.hpp"
#include "jit.hpp"
#include "scene_render.hpp"

#include "isf/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace isf::cli {

namespace {

std::atomic<int> g_stop{0};
extern "C" void on_stop(int) { g_stop.store(1); }

using Clock = std::chrono::steady_clock;
double ms_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
}

// One compiled surface and its renderer.
struct Live {
    std::unique_ptr<FrontendResult> fr;
    Jit* jit = nullptr;
    Kernels k;
    std::vector<double> params;
    isf_renderer* r = nullptr;
    ~Live() {
        isf_renderer_destroy(r);
        if (jit && k.handle) jit->release(k.handle);
    }
};

// Compiles the file and starts its render; null (after printing why) when it has errors.
std::unique_ptr<Live> load(const Args& a, Jit& jit, int width, int height) {
    auto live = std::make_unique<Live>();
    live->fr = front(a);
    if (!live->fr) return nullptr;
    if (!param_values(live->fr->graph, a, live->params)) return nullptr;
    std::string err;
    if (!jit.compile(live->fr->graph, live->k, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return nullptr;
    }
    live->jit = &jit;
    isf_view view = view_of(live->fr->scene, width, height);
    isf_shading sh = shading_of(live->fr->scene);
    isf_bounds b = bounds_of(live->fr->scene);
    isf_render_options ro;
    isf_render_options_default(&ro);
    isf_surface surf{live->k.point, live->k.raa, live->params.data(), int(live->params.size()), live->k.value};
    char rerr[256];
    live->r = isf_renderer_create(&view, &sh, &b, &surf, &ro, rerr, sizeof rerr);
    if (!live->r) {
        std::fprintf(stderr, "isfc: error: cannot render %s: %s\n", a.positional[0].c_str(), rerr);
        return nullptr;
    }
    return live;
}

// What changes when a file is saved (an editor may write in place or replace the file): checked every
// 20 ms, and the text read and compared only when it changed.
struct Stamp {
    long long sec = 0, nsec = 0, size = -1, ino = 0;
    bool operator!=(const Stamp& o) const { return sec != o.sec || nsec != o.nsec || size != o.size || ino != o.ino; }
};
Stamp stamp_of(const std::string& path) {
    struct stat st;
    Stamp s;
    if (::stat(path.c_str(), &st) == 0) s = {st.st_mtim.tv_sec, st.st_mtim.tv_nsec, (long long)st.st_size, (long long)st.st_ino};
    return s;
}

uint8_t to8(float v) {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return uint8_t(std::lround(255 * v)); // as the image files store it
}

// The image as 24-bit colour half blocks ("▀": the upper pixel the foreground, the lower one the
// background), scaled to fit cols columns, drawn from the top left of the terminal.
std::string terminal_frame(const std::vector<float>& rgb, int w, int h, int cols, const std::string& status) {
    int tw = std::max(1, std::min(cols, w));
    int th = std::max(1, int(std::lround(double(h) * tw / w)));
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

} // namespace

int cmd_preview(const Args& a) {
    a.only({"--preview-file", "--terminal", "--width", "--height", "--refresh", "--param", "-q", "--quiet"});
    if (a.positional.size() != 1) usage_error("'preview' takes one FILE.isf");
    const std::string input = a.positional[0];
    const std::string out = a.value("--preview-file");
    bool terminal = a.has("--terminal");
    if (out.empty() && !terminal) {
        if (!isatty(1)) usage_error("'preview' needs --preview-file FILE.png, or a terminal (--terminal)");
        terminal = true;
    }
    uint64_t width = a.count("--width", 0, ISF_MAX_SIDE), height = a.count("--height", 0, ISF_MAX_SIDE);
    if ((a.has("--width") && width == 0) || (a.has("--height") && height == 0))
        usage_error("an image needs at least one pixel in each direction");
    double refresh_ms = a.number("--refresh", 200, 10, 60000);
    bool quiet = a.has("-q") || a.has("--quiet");
    if (!out.empty()) {
        std::string why = check_output_path(out, input);
        if (!why.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
            return 1;
        }
        preload_image_module();
    }
    std::string text, err;
    Stamp stamp = stamp_of(input);
    if (!read_file(input, text, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    int cols = 80;
    if (terminal) {
        winsize ws{};
        if (ioctl(1, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) cols = ws.ws_col;
        std::fputs("\x1b[2J", stdout);
    }

    auto jit = Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    auto old_int = std::signal(SIGINT, on_stop);
    auto old_term = std::signal(SIGTERM, on_stop);
    auto changed_at = Clock::now();
    std::unique_ptr<Live> live = load(a, *jit, int(width), int(height));
    if (!live && !quiet) std::fprintf(stderr, "isfc: preview: waiting for a good version of %s\n", input.c_str());
    bool fresh = true;       // no frame shown since the last (re)load
    bool shown_done = false; // the finished image is shown
    unsigned reloads = 0;
    auto next_poll = Clock::now(), next_frame = Clock::now();
    std::vector<float> rgb;
    int rc = 0;
    while (!g_stop.load()) {
        auto now = Clock::now();
        bool done = true;
        if (live) {
            isf_stats st;
            isf_renderer_stats(live->r, &st);
            done = st.done;
            if (!done) {
                // the first frame of a (re)load comes after a few iterations: the coarse estimate at once
                double slice = fresh ? 0 : std::max(1.0, std::min(ms_between(now, next_frame), 100.0)) / 1000;
                done = isf_renderer_step(live->r, fresh ? 64 : 0, slice);
            }
        }
        now = Clock::now();
        if (live && (fresh || now >= next_frame || (done && !shown_done))) {
            const isf_camera* cam = isf_renderer_camera(live->r);
            int w = cam->width, h = cam->height;
            rgb.assign(3 * size_t(w) * h, 0);
            isf_image img{rgb.data(), nullptr, nullptr, nullptr, nullptr};
            isf_renderer_snapshot(live->r, &img);
            isf_stats st;
            isf_renderer_stats(live->r, &st);
            char status[256];
            std::snprintf(status, sizeof status, "%s: %llu iterations, top <f> %.3g, %.2f s%s", input.c_str(),
                          (unsigned long long)st.iterations, st.top_variance, st.seconds, st.done ? ", done" : "");
            if (!out.empty()) {
                std::string e = write_image(out, w, h, 3, rgb.data());
                if (!e.empty()) {
                    std::fprintf(stderr, "isfc: error: %s\n", e.c_str());
                    rc = 1;
                    break;
                }
            }
            if (terminal) {
                std::fputs(terminal_frame(rgb, w, h, cols, status).c_str(), stdout);
                std::fflush(stdout);
            }
            if (fresh && !quiet)
                std::fprintf(stderr, "isfc: preview: %s %s; first frame %.0f ms after the change\n",
                             reloads ? "reloaded" : "loaded", input.c_str(), ms_between(changed_at, Clock::now()));
            if (st.done && !shown_done && !quiet)
                std::fprintf(stderr, "isfc: preview: done (%llu iterations, %.2f s)\n", (unsigned long long)st.iterations,
                             st.seconds);
            fresh = false;
            shown_done = st.done;
            next_frame = now + std::chrono::microseconds(int64_t(refresh_ms * 1000));
        }
        if (now >= next_poll) {
            next_poll = now + std::chrono::milliseconds(20);
            std::string t;
            Stamp s = stamp_of(input);
            if (s != stamp && read_file(input, t, err) && (stamp = s, t != text)) {
                text = std::move(t);
                changed_at = Clock::now();
                auto next = load(a, *jit, int(width), int(height));
                if (next) {
                    live = std::move(next);
                    reloads++;
                    fresh = true;
                    shown_done = false;
                } else if (!quiet) {
                    std::fprintf(stderr, "isfc: preview: %s has errors; keeping the last good surface\n", input.c_str());
                }
            }
        }
        if (!live || (done && shown_done)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    return rc;
}

} // namespace isf::cli
