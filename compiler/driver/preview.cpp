// isfc preview: a live view for editing in one's own editor.  The file is compiled and rendered
// progressively (live.hpp: a refiner thread, and a display thread that shows the current estimate every
// --refresh milliseconds), in a window when there is a display (a drag orbits, the wheel zooms, keys
// 1-4 pick the buffer shown), in the terminal as 24-bit colour half blocks, and/or rewritten into
// --preview-file.  The file is watched (its modification time, size and inode every 20 ms, then its
// text): on every change it is recompiled and the render restarts from the coarse estimate, with the
// camera where the viewer left it unless the file's camera changed; an edit with errors prints them and
// keeps the last good surface and its image.  Ctrl-C (or SIGTERM, or closing the window) ends it.
#include "cli.hpp"
#include "image_io.hpp"
#include "jit.hpp"
#include "live.hpp"
#include "scene_render.hpp"
#include "window.hpp"

#include "isf/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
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

// The surface of the file, compiled; null after printing why.
std::shared_ptr<Compiled> load(const Args& a, Jit& jit, std::vector<double>& params) {
    auto t0 = Clock::now();
    auto fr = front(a);
    if (!fr) return nullptr;
    if (!param_values(fr->graph, a, params)) return nullptr;
    std::string err;
    auto c = compile_kernels(std::move(fr), jit, err);
    if (!c) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return nullptr;
    }
    c->compile_ms = ms_between(t0, Clock::now());
    return c;
}

bool same_camera(const Scene& a, const Scene& b) {
    return a.eye == b.eye && a.target == b.target && a.up == b.up && a.fov_deg == b.fov_deg;
}

} // namespace

int cmd_preview(const Args& a) {
    a.only({"--preview-file", "--terminal", "--window", "--width", "--height", "--refresh", "--param", "-q", "--quiet",
            "--lod"});
    if (a.positional.size() != 1) usage_error("'preview' takes one FILE.isf");
    const std::string input = a.positional[0];
    const std::string out = a.value("--preview-file");
    bool terminal = a.has("--terminal"), want_window = a.has("--window");
    uint64_t width = a.count("--width", 0, ISF_MAX_SIDE), height = a.count("--height", 0, ISF_MAX_SIDE);
    if ((a.has("--width") && width == 0) || (a.has("--height") && height == 0))
        usage_error("an image needs at least one pixel in each direction");
    double refresh_ms = a.number("--refresh", 200, 10, 60000);
    bool quiet = a.has("-q") || a.has("--quiet");
    if (want_window && !window_supported()) {
        std::fprintf(stderr, "isfc: error: --window: isfc was built without SDL2 (install libsdl2-dev and rebuild)\n");
        return 1;
    }
    // with no output named: a window when there is a display, else the terminal
    bool try_window = want_window || (out.empty() && !terminal && window_supported() && std::getenv("DISPLAY"));
    if (out.empty() && !terminal && !try_window) {
        if (!isatty(1)) usage_error("'preview' needs --preview-file FILE.png, --window or a terminal (--terminal)");
        terminal = true;
    }
    if (!out.empty()) {
        std::string why = check_output_path(out, input);
        if (!why.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
            return 1;
        }
        if (!image_written_without_module(out)) preload_image_module();
    }
    std::string text, err;
    Stamp stamp = stamp_of(input);
    if (!read_file(input, text, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    auto jit = Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    auto old_int = std::signal(SIGINT, on_stop);
    auto old_term = std::signal(SIGTERM, on_stop);
    auto changed_at = Clock::now();
    std::vector<double> params;
    std::shared_ptr<Compiled> c = load(a, *jit, params);
    if (!c && !quiet) std::fprintf(stderr, "isfc: preview: waiting for a good version of %s\n", input.c_str());

    std::unique_ptr<Window> window;
    if (try_window) {
        Scene sc = c ? c->fr->scene : Scene{};
        int w = width ? int(width) : sc.width, h = height ? int(height) : sc.height;
        window = Window::open(w, h, "isfc preview: " + input, err);
        if (!window) {
            if (want_window) {
                std::fprintf(stderr, "isfc: error: cannot open a window: %s\n", err.c_str());
                std::signal(SIGINT, old_int);
                std::signal(SIGTERM, old_term);
                return 1;
            }
            if (out.empty() && !terminal) {
                if (!isatty(1)) {
                    std::fprintf(stderr, "isfc: error: cannot open a window (%s), and stdout is not a terminal: use --preview-file FILE.png\n",
                                 err.c_str());
                    std::signal(SIGINT, old_int);
                    std::signal(SIGTERM, old_term);
                    return 1;
                }
                terminal = true;
            }
        }
    }
    LiveOutputs lo;
    lo.file = out;
    lo.terminal = terminal;
    lo.window = window.get();
    lo.label = input;
    if (terminal) {
        winsize ws{};
        if (ioctl(1, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) lo.cols = ws.ws_col;
        std::fputs("\x1b[2J", stdout);
    }
    if (!quiet)
        lo.on_done = [](const isf_stats& st) {
            std::lock_guard<std::mutex> lock(output_mutex());
            std::fprintf(stderr, "isfc: preview: done (%llu iterations, %.2f s)\n", (unsigned long long)st.iterations, st.seconds);
        };
    LiveView live(lo, refresh_ms);
    live.set_lod(a.number("--lod", 0, 0, 1e6));
    Scene file_scene, view_scene; // the camera of the file, and the one shown (moved in the window)
    unsigned reloads = 0;
    int rc = 0;
    // (re)starts the render of c with the camera of view_scene
    auto restart = [&](bool report) {
        Scene sc = view_scene; // (the file's scene, with the camera where the window moved it)
        if (width) sc.width = int(width);
        if (height) sc.height = int(height);
        if (!live.start(c, sc, params, err)) {
            std::fprintf(stderr, "isfc: error: cannot render %s: %s\n", input.c_str(), err.c_str());
            return false;
        }
        if (report && !quiet) {
            std::lock_guard<std::mutex> lock(output_mutex());
            std::fprintf(stderr, "isfc: preview: %s %s; first frame %.0f ms after the change\n", reloads ? "reloaded" : "loaded",
                         input.c_str(), ms_between(changed_at, Clock::now()));
        }
        return true;
    };
    if (c) {
        file_scene = view_scene = c->fr->scene;
        if (!restart(true)) c = nullptr;
    }
    auto next_poll = Clock::now();
    while (!g_stop.load()) {
        if (window) {
            window->wait(20);
            WindowEvents ev = window->take();
            if (ev.quit) break;
            if (ev.aov >= 0) live.set_aov(Aov(ev.aov));
            if (c && (ev.orbit_dx != 0 || ev.orbit_dy != 0 || ev.zoom != 0)) {
                int w = width ? int(width) : view_scene.width, h = height ? int(height) : view_scene.height;
                orbit(view_scene, -ev.orbit_dx * 180.0 / w, ev.orbit_dy * 180.0 / h);
                if (ev.zoom) isf::cli::zoom(view_scene, std::pow(1.1, ev.zoom));
                restart(false);
            }
        } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        std::string failure = live.failure();
        if (!failure.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", failure.c_str());
            rc = 1;
            break;
        }
        auto now = Clock::now();
        if (now >= next_poll) {
            next_poll = now + std::chrono::milliseconds(20);
            std::string t;
            Stamp s = stamp_of(input);
            if (s != stamp && read_file(input, t, err) && (stamp = s, t != text)) {
                text = std::move(t);
                changed_at = Clock::now();
                std::vector<double> next_params;
                auto next = load(a, *jit, next_params);
                if (next) {
                    Scene old_file = file_scene, old_view = view_scene;
                    // the camera stays where the viewer moved it, unless the file's camera changed
                    if (!same_camera(next->fr->scene, file_scene)) view_scene = next->fr->scene;
                    else {
                        Scene keep = view_scene;
                        view_scene = next->fr->scene;
                        view_scene.eye = keep.eye, view_scene.target = keep.target, view_scene.up = keep.up,
                        view_scene.fov_deg = keep.fov_deg;
                    }
                    file_scene = next->fr->scene;
                    auto prev = std::move(c);
                    std::vector<double> prev_params = params;
                    c = std::move(next);
                    params = std::move(next_params);
                    reloads++;
                    if (!restart(true)) { // (the renderer refused the new settings: the last good surface stays)
                        c = std::move(prev);
                        params = std::move(prev_params);
                        file_scene = old_file, view_scene = old_view;
                    }
                } else if (!quiet) {
                    std::lock_guard<std::mutex> lock(output_mutex());
                    std::fprintf(stderr, "isfc: preview: %s has errors; keeping the last good surface\n", input.c_str());
                }
            }
        }
    }
    live.stop();
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    return rc;
}

} // namespace isf::cli
