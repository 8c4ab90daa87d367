// isfc repl: an interactive session.  Definitions (let, fn, param, surface, camera, light, image,
// bounds) are typed one or more at a time, over as many lines as they need; each replaces the
// definition of the same name (session.hpp), the session is recompiled, and the live view (live.hpp:
// a window, the terminal's top rows, or a preview file) restarts from the coarse estimate.  An input
// with errors prints them with their caret and changes nothing: the last good surface and its image
// stay.  Commands start with ':' (:help lists them).  Line editing and history come from libedit
// when stdin is a terminal; piped input is read line by line (for scripts and tests).
#include "cli.hpp"
#include "image_io.hpp"
#include "live.hpp"
#include "scene_render.hpp"
#include "session.hpp"
#include "window.hpp"

#include "lang/parser.hpp"

#include <histedit.h>

#include <atomic>
#include <cerrno>
#include <cstdarg>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cwchar>
#include <fcntl.h>
#include <iostream>
#include <poll.h>
#include <sstream>
#include <sys/ioctl.h>
#include <termios.h>
#include <thread>
#include <unistd.h>

namespace isf::cli {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::atomic<int> g_interrupted{0};
std::atomic<isf_renderer*> g_foreground{nullptr}; // a :render in progress, cancelled by Ctrl-C
// The prompt's wake-up: the handler writes a byte that the prompt's read waits for beside stdin.  An
// EINTR alone would race: a Ctrl-C that lands after libedit's last check and before its read() (a
// preempted main thread, the refiners busy on every core) would wait for the next key.
int g_wake[2] = {-1, -1};
extern "C" void on_interrupt(int) {
    int e = errno;
    g_interrupted.store(1);
    if (isf_renderer* r = g_foreground.load()) isf_renderer_cancel(r);
    if (g_wake[1] >= 0) (void)!write(g_wake[1], "i", 1);
    errno = e;
}

const char* kHelp = R"(Type definitions, as in an .isf file; each replaces the one of the same name:
  let r = 1;   param k = 0.5;   fn f(q) = ...;   surface = sphere(p, r);   camera { ... }   ...
An input may span lines: it ends at the ';' or '}' that completes it (an empty line ends it too).
Commands:
  :help                      this text
  :list                      the session, as the file :save writes (with line numbers)
  :load FILE.isf             replace the session by a file's definitions
  :save FILE.isf             write the session as a file that 'isfc render' accepts
  :render FILE [W H]         render the surface to completion into an image (any format: .png .exr ...)
  :param                     list the params;  :param NAME VALUE  set one (no recompilation)
  :camera                    show the camera; :camera eye|target|up X Y Z, :camera fov DEG,
                             :camera orbit AZ [EL] (degrees about the target), :camera zoom FACTOR
  :size W H                  the image size
  :show shade|depth|normal|variance   the buffer the preview shows
  :stats                     compile time and render statistics
  :lod [E]                   show or set the level of detail: drop the octaves of fractal noise finer
                             than E pixel footprints (0: off, the exact surface)
  :quit                      leave (also Ctrl-D)
)";

std::string trim(const std::string& s) {
    size_t a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::string trim_right(std::string s) {
    while (!s.empty() && std::strchr(" \t\r\n", s.back())) s.pop_back();
    return s;
}

std::vector<std::string> words(const std::string& s) {
    std::istringstream in(s);
    std::vector<std::string> w;
    for (std::string t; in >> t;) w.push_back(t);
    return w;
}

std::string vec_text(const Vec3d& v) {
    return "[" + repl::number_text(v[0]) + ", " + repl::number_text(v[1]) + ", " + repl::number_text(v[2]) + "]";
}

void say(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
void say(const char* fmt, ...) {
    std::lock_guard<std::mutex> lock(output_mutex());
    va_list ap;
    va_start(ap, fmt);
    std::vprintf(fmt, ap);
    va_end(ap);
    std::fflush(stdout);
}

void complain(const std::string& s) {
    std::lock_guard<std::mutex> lock(output_mutex());
    std::fputs(s.c_str(), stderr);
    std::fflush(stderr);
}

struct Repl {
    const Args& a;
    Jit& jit;
    LiveView* live = nullptr;
    std::vector<repl::Entry> entries; // the last good session
    std::shared_ptr<Compiled> c;      // compiled from it (null: no surface yet)
    Scene scene;                      // its scene, with the :camera and :size changes
    std::vector<double> params;       // its params' values, with the :param changes
    double lod = 0;                   // the level of detail (--lod, :lod) of the preview and :render
    std::mutex mu;                    // the state above, shared with the window's thread
    bool color = false;

    Repl(const Args& args, Jit& j) : a(args), jit(j) {}

    bool has_surface(const std::vector<repl::Entry>& es) const {
        for (const auto& e : es)
            if (e.key == "surface") return true;
        return false;
    }

    // Compiles a candidate session.  The new pieces came from `src` (named src_name, its first line
    // being line first_line of what the user typed): diagnostics inside them point there, the others
    // into the session.  Returns the frontend result, or null after printing the errors.
    std::unique_ptr<FrontendResult> check(const std::vector<repl::Entry>& cand, const std::vector<repl::Piece>& pieces,
                                          const std::string& src, const std::string& src_name, size_t pad) {
        std::vector<size_t> begins;
        std::string text = repl::session_text(cand, &begins);
        bool dummy = !has_surface(cand);
        if (dummy) text += "surface = 1;\n"; // (definitions are checked before there is a surface)
        FrontendOptions opt;
        opt.max_kernel_nodes = a.count("--max-nodes", opt.max_kernel_nodes, opt.lower.max_nodes);
        opt.max_seconds = a.number("--compile-time-limit", opt.max_seconds, 0, 1e6);
        auto fr = compile_source("<session>", text, opt);
        // the diagnostics, with those in the new input moved to its own coordinates
        SourceManager sm;
        sm.add(fr->sources.name(0), fr->sources.text(0));
        sm.add("<session>", text);
        uint32_t in_file = sm.add(src_name, std::string(pad, '\n') + src);
        auto remap = [&](Span s) {
            if (s.file != 1) return s;
            for (size_t i = 0; i < cand.size(); i++) {
                if (s.begin < begins[i] || s.begin > begins[i] + cand[i].text.size()) continue;
                for (const auto& p : pieces)
                    if (p.entry.key == cand[i].key && p.entry.text == cand[i].text) {
                        uint32_t off = uint32_t(pad + p.begin + (s.begin - begins[i]));
                        return Span{in_file, off, off + (s.end - s.begin)};
                    }
            }
            return s;
        };
        Diagnostics out;
        for (const Diagnostic& d : fr->diags.all()) {
            if (d.severity == Severity::Error) out.error(remap(d.span), d.message);
            else out.warning(remap(d.span), d.message);
            for (const Diagnostic& n : d.notes) out.note(remap(n.span), n.message);
        }
        std::string msgs = format_diagnostics(sm, out, color);
        if (!msgs.empty()) complain(msgs);
        if (!fr->ok) return nullptr;
        return fr;
    }

    // Restarts the live view with the current state.
    bool restart(std::string& why) {
        if (!c || !live) return true;
        return live->start(c, scene, params, why);
    }

    // Makes cand the session when it compiles (and renders): the new surface is JIT-compiled and the
    // live view restarts.  Otherwise prints why and keeps everything as it was.
    bool adopt(std::vector<repl::Entry> cand, const std::vector<repl::Piece>& pieces, const std::string& src,
               const std::string& src_name, size_t pad, const std::string& what) {
        auto t0 = Clock::now();
        auto fr = check(cand, pieces, src, src_name, pad);
        if (!fr) {
            complain("isfc: repl: not changed; the last good surface stays\n");
            return false;
        }
        std::lock_guard<std::mutex> lock(mu);
        if (!has_surface(cand)) {
            entries = std::move(cand);
            say("%s (no surface yet: type 'surface = ...;')\n", what.c_str());
            return true;
        }
        Scene sc = fr->scene;
        std::vector<double> pv;
        for (const auto& p : fr->graph.params) pv.push_back(p.value);
        std::string err;
        auto nc = compile_kernels(std::move(fr), jit, err);
        if (!nc) {
            complain("isfc: error: " + err + "\nisfc: repl: not changed; the last good surface stays\n");
            return false;
        }
        nc->compile_ms = ms_since(t0);
        std::swap(c, nc);
        std::swap(scene, sc);
        std::swap(params, pv);
        if (!restart(err)) {
            std::swap(c, nc), std::swap(scene, sc), std::swap(params, pv);
            restart(err); // the last good render again
            complain("isfc: error: cannot render: " + err + "\nisfc: repl: not changed; the last good surface stays\n");
            return false;
        }
        entries = std::move(cand);
        if (live)
            say("%s; compiled in %.0f ms, first frame %.0f ms later\n", what.c_str(), c->compile_ms, live->first_frame_ms());
        else
            say("%s; compiled in %.0f ms\n", what.c_str(), c->compile_ms);
        return true;
    }

    // One complete input of definitions (src_name:first_line is where it was typed).
    void definitions(const std::string& src, const std::string& src_name, size_t first_line) {
        // syntax first, in the input's own coordinates (the split into items needs it to parse)
        {
            SourceManager sm;
            uint32_t f = sm.add(src_name, std::string(first_line - 1, '\n') + src);
            Diagnostics d;
            parse(sm, f, d);
            if (d.has_errors()) {
                complain(format_diagnostics(sm, d, color) + "isfc: repl: not changed; the last good surface stays\n");
                return;
            }
        }
        std::vector<repl::Piece> pieces = repl::split_items(src);
        if (pieces.empty()) return; // comments only
        std::vector<repl::Entry> add;
        std::string what;
        for (const auto& p : pieces) {
            add.push_back(p.entry);
            bool again = false;
            for (const auto& e : entries) again = again || e.key == p.entry.key;
            std::string k = p.entry.key;
            size_t colon = k.find(':');
            std::string shown = colon == std::string::npos ? k : k.substr(0, colon) == "fn" ? "fn " + k.substr(colon + 1) : k.substr(colon + 1);
            what += (what.empty() ? "" : ", ") + std::string(again ? "redefined " : "defined ") + shown;
        }
        std::vector<repl::Entry> cand;
        {
            std::lock_guard<std::mutex> lock(mu);
            cand = repl::merged(entries, add);
        }
        adopt(std::move(cand), pieces, src, src_name, first_line - 1, what);
    }

    void load(const std::string& path) {
        std::string text, err;
        if (!read_file(path, text, err)) {
            complain("isfc: error: " + err + "\n");
            return;
        }
        SourceManager sm;
        uint32_t f = sm.add(path, text);
        Diagnostics d;
        parse(sm, f, d);
        if (d.has_errors()) {
            complain(format_diagnostics(sm, d, color) + "isfc: repl: not loaded; the session is unchanged\n");
            return;
        }
        std::vector<repl::Piece> pieces = repl::split_items(text);
        std::vector<repl::Entry> cand;
        for (const auto& p : pieces) cand.push_back(p.entry);
        cand = repl::ordered(std::move(cand));
        adopt(std::move(cand), pieces, text, path, 0, "loaded " + path + " (" + std::to_string(pieces.size()) + " definitions)");
    }

    // Replaces (or adds) the entry of key with text: the state already has the change.
    void set_entry(const std::string& key, const std::string& text) {
        repl::Entry e = repl::make_entry(text);
        for (auto& o : entries)
            if (o.key == key) {
                o = e;
                return;
            }
        entries.push_back(e);
        entries = repl::ordered(std::move(entries));
    }

    std::string camera_text() const {
        return "camera {\n    eye = " + vec_text(scene.eye) + ";\n    target = " + vec_text(scene.target) + ";\n    up = " +
               vec_text(scene.up) + ";\n    fov = " + repl::number_text(scene.fov_deg) + ";\n}";
    }
    std::string image_text() const {
        return "image { width = " + std::to_string(scene.width) + "; height = " + std::to_string(scene.height) +
               "; background = " + vec_text(scene.background) + "; }";
    }

    // After a change of camera, size or param: the live view restarts (no recompilation).
    void changed(const std::string& what) {
        std::string err;
        if (!restart(err)) {
            complain("isfc: error: cannot render: " + err + "\n");
            return;
        }
        if (live && c) say("%s; first frame %.0f ms later\n", what.c_str(), live->first_frame_ms());
        else say("%s\n", what.c_str());
    }

    void cmd_param(const std::vector<std::string>& w) {
        std::lock_guard<std::mutex> lock(mu);
        if (!c) {
            complain("isfc: repl: no surface yet, so no params\n");
            return;
        }
        const auto& gp = c->fr->graph.params;
        if (w.size() == 1) {
            if (gp.empty()) say("the surface has no params\n");
            for (size_t i = 0; i < gp.size(); i++) say("param %s = %s;\n", gp[i].name.c_str(), repl::number_text(params[i]).c_str());
            return;
        }
        double v;
        if (w.size() != 3 || !parse_double(w[2], v)) {
            complain("isfc: repl: usage: :param NAME VALUE (a finite number)\n");
            return;
        }
        for (size_t i = 0; i < gp.size(); i++)
            if (gp[i].name == w[1]) {
                params[i] = v;
                set_entry("value:" + w[1], "param " + w[1] + " = " + repl::number_text(v) + ";");
                changed("param " + w[1] + " = " + repl::number_text(v) + " (no recompilation)");
                return;
            }
        complain("isfc: repl: the surface has no param '" + w[1] + "'\n");
    }

    bool vec_args(const std::vector<std::string>& w, Vec3d& v) {
        if (w.size() != 5) return false;
        for (int i = 0; i < 3; i++)
            if (!parse_double(w[2 + i], v[i])) return false;
        return true;
    }

    void camera_changed(const std::string& what) {
        set_entry("camera", camera_text());
        changed(what);
    }

    void cmd_camera(const std::vector<std::string>& w) {
        std::lock_guard<std::mutex> lock(mu);
        if (w.size() == 1) {
            say("%s\n", camera_text().c_str());
            return;
        }
        const std::string& k = w[1];
        Scene s = scene;
        double x, y = 0;
        if ((k == "eye" || k == "target" || k == "up") && vec_args(w, k == "eye" ? s.eye : k == "target" ? s.target : s.up)) {
            if (s.eye == s.target) return complain("isfc: repl: the eye and the target must differ\n");
            if (s.up == Vec3d{0, 0, 0}) return complain("isfc: repl: 'up' must not be the zero vector\n");
        } else if (k == "fov" && w.size() == 3 && parse_double(w[2], x)) {
            if (!(x > 0 && x < 180)) return complain("isfc: repl: the field of view is between 0 and 180 degrees\n");
            s.fov_deg = x;
        } else if (k == "orbit" && (w.size() == 3 || w.size() == 4) && parse_double(w[2], x) && (w.size() == 3 || parse_double(w[3], y))) {
            orbit(s, x, y);
        } else if (k == "zoom" && w.size() == 3 && parse_double(w[2], x)) {
            if (!(x > 0)) return complain("isfc: repl: the zoom factor must be positive\n");
            zoom(s, x);
        } else {
            return complain("isfc: repl: usage: :camera [eye|target|up X Y Z | fov DEG | orbit AZ [EL] | zoom FACTOR]\n");
        }
        scene.eye = s.eye, scene.target = s.target, scene.up = s.up, scene.fov_deg = s.fov_deg;
        camera_changed("camera: eye " + vec_text(scene.eye) + ", target " + vec_text(scene.target) + ", fov " +
                       repl::number_text(scene.fov_deg));
    }

    void cmd_size(const std::vector<std::string>& w) {
        uint64_t W, H;
        if (w.size() != 3 || !parse_uint(w[1], kMaxImageSide, W) || !parse_uint(w[2], kMaxImageSide, H) || !W || !H)
            return complain("isfc: repl: usage: :size W H (1 to " + std::to_string(kMaxImageSide) + " pixels each)\n");
        std::lock_guard<std::mutex> lock(mu);
        int oldw = scene.width, oldh = scene.height;
        scene.width = int(W), scene.height = int(H);
        std::string err;
        if (!restart(err)) {
            scene.width = oldw, scene.height = oldh;
            restart(err);
            return complain("isfc: error: cannot render at " + w[1] + "x" + w[2] + ": " + err + "\n");
        }
        set_entry("image", image_text());
        say("size %dx%d%s\n", scene.width, scene.height, live && c ? (", first frame " + std::to_string(int(live->first_frame_ms())) + " ms later").c_str() : "");
    }

    void cmd_lod(const std::vector<std::string>& w) {
        double e;
        if (w.size() == 1) return say("lod %g%s\n", lod, lod > 0 ? " pixel footprints" : " (off: the exact surface)");
        if (w.size() != 2 || !parse_double(w[1], e) || !(e >= 0 && e <= 1e6))
            return complain("isfc: repl: usage: :lod E (drop octaves finer than E pixel footprints, 0 to 1e6; 0: off)\n");
        std::lock_guard<std::mutex> lock(mu);
        double old = lod;
        lod = e;
        if (live) {
            live->set_lod(e);
            std::string err;
            if (c && !restart(err)) {
                lod = old;
                live->set_lod(old);
                restart(err);
                return complain("isfc: error: cannot render with lod " + w[1] + ": " + err + "\n");
            }
        }
        say("lod %g\n", lod);
    }

    void cmd_render(const std::vector<std::string>& w) {
        uint64_t W = 0, H = 0;
        if ((w.size() != 2 && w.size() != 4) ||
            (w.size() == 4 && (!parse_uint(w[2], kMaxImageSide, W) || !parse_uint(w[3], kMaxImageSide, H) || !W || !H)))
            return complain("isfc: repl: usage: :render FILE [W H]\n");
        std::shared_ptr<Compiled> cc;
        Scene s;
        std::vector<double> pv;
        {
            std::lock_guard<std::mutex> lock(mu);
            cc = c, s = scene, pv = params;
        }
        if (!cc) return complain("isfc: repl: no surface yet: nothing to render\n");
        std::string why = check_output_path(w[1], "");
        if (!why.empty()) return complain("isfc: error: " + why + "\n");
        if (!image_written_without_module(w[1])) preload_image_module();
        // the options and steps of 'isfc render FILE -o OUT', so that the image is the same
        isf_render_options ro;
        isf_render_options_default(&ro);
        ro.lod = lod;
        std::string err;
        isf_renderer* r = api_renderer(cc->k, cc->fr->graph, pv, scene_c(s, int(W), int(H)), &ro, err);
        if (!r) return complain("isfc: error: cannot render: " + err + "\n");
        g_interrupted.store(0);
        g_foreground.store(r);
        while (!isf_renderer_step(r, 0, 0.1)) {
            isf_stats st;
            isf_renderer_stats(r, &st);
            if (st.cancelled) break;
        }
        g_foreground.store(nullptr);
        isf_stats st;
        isf_renderer_stats(r, &st);
        if (!st.done) {
            isf_renderer_destroy(r);
            return complain("isfc: repl: :render interrupted; " + w[1] + " not written\n");
        }
        std::vector<float> rgb(3 * size_t(st.width) * st.height);
        isf_image img{rgb.data(), nullptr, nullptr, nullptr, nullptr};
        isf_renderer_snapshot(r, &img);
        isf_renderer_destroy(r);
        std::string e = write_image(w[1], st.width, st.height, 3, rgb.data());
        if (!e.empty()) return complain("isfc: error: " + e + "\n");
        say("wrote %s (%dx%d, %llu iterations, %.2f s)\n", w[1].c_str(), st.width, st.height, (unsigned long long)st.iterations,
            st.seconds);
    }

    void cmd_save(const std::vector<std::string>& w) {
        if (w.size() != 2) return complain("isfc: repl: usage: :save FILE.isf\n");
        std::string why = check_output_file(w[1], "");
        if (!why.empty()) return complain("isfc: error: " + why + "\n");
        std::string text;
        {
            std::lock_guard<std::mutex> lock(mu);
            text = "// saved by isfc repl\n" + repl::session_text(entries);
        }
        std::string e = write_text_file(w[1], text);
        if (!e.empty()) return complain("isfc: error: " + e + "\n");
        say("saved %s\n", w[1].c_str());
    }

    void cmd_list() {
        std::lock_guard<std::mutex> lock(mu);
        std::string t = repl::session_text(entries);
        if (t.empty()) return say("(the session is empty)\n");
        std::istringstream in(t);
        int n = 1;
        for (std::string line; std::getline(in, line); n++) say("%4d  %s\n", n, line.c_str());
    }

    void cmd_stats() {
        std::lock_guard<std::mutex> lock(mu);
        if (!c) return say("no surface yet\n");
        say("surface: %zu operations, compiled in %.0f ms\n", c->fr->graph.nodes.size(), c->compile_ms);
        if (!live) return;
        isf_stats st = live->stats();
        say("render: %dx%d, %llu iterations, %.2f s, %s; top <f> %.3g; %llu leaves, %llu cells discarded; %.1f MiB\n",
            st.width, st.height, (unsigned long long)st.iterations, st.seconds, st.done ? "done" : "refining", st.top_variance,
            (unsigned long long)st.leaves, (unsigned long long)st.cells_discarded, st.memory_bytes / 1048576.0);
        say("showing: %s\n", aov_name(live->aov()));
    }

    // A command line (starting with ':'); false to quit.
    bool command(const std::string& line) {
        std::vector<std::string> w = words(line);
        const std::string& k = w[0];
        if (k == ":quit" || k == ":q" || k == ":exit") return false;
        if (k == ":help" || k == ":h" || k == ":?") say("%s", kHelp);
        else if (k == ":list") cmd_list();
        else if (k == ":load" && w.size() == 2) load(w[1]);
        else if (k == ":load") complain("isfc: repl: usage: :load FILE.isf\n");
        else if (k == ":save") cmd_save(w);
        else if (k == ":render") cmd_render(w);
        else if (k == ":param") cmd_param(w);
        else if (k == ":camera") cmd_camera(w);
        else if (k == ":size") cmd_size(w);
        else if (k == ":stats") cmd_stats();
        else if (k == ":lod") cmd_lod(w);
        else if (k == ":show") {
            Aov v;
            if (w.size() != 2 || !parse_aov(w[1], v)) complain("isfc: repl: usage: :show shade|depth|normal|variance\n");
            else if (!live) complain("isfc: repl: there is no preview (--no-preview)\n");
            else {
                live->set_aov(v);
                say("showing %s\n", aov_name(v));
            }
        } else {
            complain("isfc: repl: unknown command '" + k + "' (:help lists the commands)\n");
        }
        return true;
    }
};

// Input: libedit on a terminal, plain lines otherwise.
struct Input {
    EditLine* el = nullptr;
    History* hist = nullptr;
    std::string history_path;
    static inline const char* prompt_text = "isf> ";
    static const char* prompt(EditLine*) { return prompt_text; }

    explicit Input(bool interactive) {
        if (!interactive) return;
        el = el_init("isfc", stdin, stdout, stderr);
        if (!el) return;
        hist = history_init();
        HistEvent ev;
        history(hist, &ev, H_SETSIZE, 1000);
        history(hist, &ev, H_SETUNIQUE, 1);
        if (const char* home = std::getenv("HOME")) {
            history_path = std::string(home) + "/.isfc_history";
            history(hist, &ev, H_LOAD, history_path.c_str());
        }
        el_set(el, EL_EDITOR, "emacs");
        el_set(el, EL_PROMPT, &Input::prompt);
        el_set(el, EL_HIST, history, hist);
        el_set(el, EL_SIGNAL, 1);
        if (g_wake[0] < 0 && pipe(g_wake) == 0)
            for (int fd : g_wake) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK), fcntl(fd, F_SETFD, FD_CLOEXEC);
        if (g_wake[0] >= 0) el_set(el, EL_GETCFN, &Input::read_char);
        // Ctrl-C at the prompt is a key, not a signal: the terminal's ISIG is off while libedit edits,
        // and ^C ends the line as interrupted.  A SIGINT has races no handler closes (libedit re-raises
        // it while the main thread still blocks it, so another thread takes it, or it lands between two
        // reads); a key cannot be lost.  Between prompts (a command, a compile) ISIG is on and Ctrl-C
        // is SIGINT, which cancels a :render.
        // (read_char notes the ^C; ed-newline ends the line.  Not EL_ADDFN: libedit never frees the
        // names it copies, and LeakSanitizer says so.)
        if (g_wake[0] >= 0) { // (with our reader only: it is what tells the ^C from an Enter)
            el_set(el, EL_BIND, "^C", "ed-newline", static_cast<const char*>(nullptr));
            el_set(el, EL_SETTY, "-d", "-isig", static_cast<const char*>(nullptr));
        }
    }
    static inline bool ctrl_c = false;
    // Empties the wake-up pipe: a Ctrl-C between two prompts (a compile, a command) drops nothing.
    static void drain_wake() {
        char b[64];
        while (g_wake[0] >= 0 && read(g_wake[0], b, sizeof b) > 0) {
        }
    }
    // libedit's character reader: a character from stdin (1), its end (0), or -1 with EINTR once a
    // Ctrl-C has written to the wake-up pipe, whenever it came.  Multibyte characters are decoded as
    // libedit's own reader does (mbrtowc in the current locale; a byte that starts no character is
    // taken as it is).
    static int read_char(EditLine*, wchar_t* out) {
        std::mbstate_t st{};
        while (true) {
            pollfd p[2] = {{0, POLLIN, 0}, {g_wake[0], POLLIN, 0}};
            int n = poll(p, 2, -1);
            if (n < 0 && errno != EINTR) return -1;
            if (n < 0) continue; // another signal (SIGWINCH: libedit's handler has resized)
            if (p[1].revents & POLLIN) {
                drain_wake();
                errno = EINTR;
                return -1;
            }
            if (!(p[0].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            char c;
            ssize_t r = read(0, &c, 1);
            if (r == 0) return 0;
            if (r < 0) {
                if (errno == EINTR || errno == EAGAIN) continue;
                return -1;
            }
            wchar_t w;
            size_t k = std::mbrtowc(&w, &c, 1, &st);
            if (k == size_t(-2)) continue; // the rest of a multibyte character follows
            if (k == size_t(-1)) w = wchar_t(static_cast<unsigned char>(c)), st = std::mbstate_t{};
            else if (k == 0) w = 0;
            if (w == 3) ctrl_c = true; // ^C: the line ends (bound to ed-newline) and is dropped
            *out = w;
            return 1;
        }
    }
    // While a terminal preview draws at the top of the screen, the terminal must not echo keys itself:
    // between two prompts (a command running, a compile) it would echo them wherever the cursor is at
    // that moment, inside the image when a frame is being drawn.  With ECHO off outside the prompt too,
    // keys typed ahead wait in the terminal and libedit echoes them on the prompt's line once it reads.
    void no_echo_between_prompts() {
        if (!el || echo_off) return;
        if (tcgetattr(0, &saved_tty) != 0) return;
        termios t = saved_tty;
        t.c_lflag &= ~tcflag_t(ECHO);
        if (tcsetattr(0, TCSADRAIN, &t) != 0) return;
        echo_off = true;
        el_set(el, EL_SETTY, "-x", "-echo", static_cast<const char*>(nullptr)); // libedit's execute mode: no echo
    }
    ~Input() {
        if (hist) {
            HistEvent ev;
            if (!history_path.empty()) history(hist, &ev, H_SAVE, history_path.c_str());
            history_end(hist);
        }
        if (el) el_end(el);
        if (echo_off) tcsetattr(0, TCSADRAIN, &saved_tty);
    }
    bool echo_off = false;
    termios saved_tty{};
    // One line, without its newline; false at the end of the input.  interrupted: Ctrl-C was pressed.
    bool line(bool continuing, std::string& out, bool& interrupted) {
        interrupted = false;
        if (el) {
            prompt_text = continuing ? "...> " : "isf> ";
            int n = 0;
            g_interrupted.store(0);
            drain_wake();
            ctrl_c = false;
            const char* s = el_gets(el, &n);
            if (ctrl_c) {
                interrupted = true;
                return true;
            }
            if (!s) {
                if (g_interrupted.load() || (n < 0 && errno == EINTR)) {
                    interrupted = true;
                    return true;
                }
                return false;
            }
            out.assign(s, size_t(n));
            while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
            return true;
        }
        if (!std::getline(std::cin, out)) return false;
        if (!out.empty() && out.back() == '\r') out.pop_back();
        return true;
    }
    // One entry of the history: a command, or a whole input however many lines it took (recalled, it
    // comes back whole, its lines joined by newlines).
    void remember(const std::string& text) {
        if (!hist || trim(text).empty()) return;
        HistEvent ev;
        history(hist, &ev, H_ENTER, text.c_str());
    }
};

} // namespace

int cmd_repl(const Args& a) {
    a.only({"--preview-file", "--terminal", "--window", "--no-preview", "--refresh", "-q", "--quiet", "--max-nodes",
            "--compile-time-limit", "--lod"});
    if (a.positional.size() > 1) usage_error("'repl' takes at most one FILE.isf to start from");
    std::string out = a.value("--preview-file");
    bool no_preview = a.has("--no-preview"), terminal = a.has("--terminal"), want_window = a.has("--window");
    if (no_preview && (terminal || want_window || !out.empty()))
        usage_error("'--no-preview' and a preview option (--window, --terminal, --preview-file) contradict each other");
    double refresh_ms = a.number("--refresh", 100, 10, 60000);
    bool interactive = isatty(0) && isatty(1);
    if (want_window && !window_supported()) {
        std::fprintf(stderr, "isfc: error: --window: isfc was built without SDL2 (install libsdl2-dev and rebuild)\n");
        return 1;
    }
    if (!out.empty()) {
        std::string why = check_output_path(out, "");
        if (!why.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
            return 1;
        }
        if (!image_written_without_module(out)) preload_image_module();
    }
    std::string err;
    auto jit = Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    // the preview: asked for, or by default a window when there is a display, else the terminal's top
    // rows when this is an interactive terminal, else none
    std::unique_ptr<Window> window;
    bool default_preview = !no_preview && !terminal && !want_window && out.empty();
    if (want_window || (default_preview && window_supported() && std::getenv("DISPLAY"))) {
        window = Window::open(800, 600, "isfc repl", err);
        if (!window && want_window) {
            std::fprintf(stderr, "isfc: error: cannot open a window: %s\n", err.c_str());
            return 1;
        }
    }
    if (default_preview && !window && interactive) terminal = true;
    LiveOutputs lo;
    lo.file = out;
    lo.window = window.get();
    lo.label = "isfc repl";
    int term_rows = 0, scroll_top = 0;
    if (terminal) {
        winsize ws{};
        int cols = 80, rows = 24;
        if (ioctl(1, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) cols = ws.ws_col, rows = ws.ws_row;
        term_rows = rows;
        if (rows < 14) {
            std::fprintf(stderr, "isfc: repl: the terminal has %d rows; the preview needs 14 (no preview)\n", rows);
            terminal = false;
        } else {
            lo.terminal = true;
            lo.keep_cursor = true;
            lo.cols = cols;
            lo.rows = std::min(rows - 9, (rows * 2) / 3);
            scroll_top = lo.rows + 2; // the image, its status line, then the prompt's region
            // clear, keep the top rows for the image, and put the cursor in the region below
            std::printf("\x1b[2J\x1b[%d;%dr\x1b[%d;1H", scroll_top, rows, scroll_top);
            std::fflush(stdout);
        }
    }
    bool any_preview = lo.terminal || lo.window || !lo.file.empty();
    std::unique_ptr<LiveView> live;
    if (any_preview) live = std::make_unique<LiveView>(lo, refresh_ms);

    Repl repl(a, *jit);
    repl.live = live.get();
    repl.lod = a.number("--lod", 0, 0, 1e6);
    if (live) live->set_lod(repl.lod);
    repl.color = a.color;

    struct sigaction sa {}, old_int {}, old_term {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; // no SA_RESTART: a read at the prompt returns, so that Ctrl-C drops the line
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);

    // the window's input: drags orbit, the wheel zooms, keys pick the buffer; closing it ends the window
    std::atomic<bool> stopping{false};
    std::thread window_thread;
    if (window) {
        window_thread = std::thread([&] {
            while (!stopping.load()) {
                if (!window->wait(50)) continue;
                WindowEvents ev = window->take();
                if (ev.quit) { // the window goes; the REPL (and any other preview) goes on
                    if (live) live->set_window(nullptr);
                    window.reset();
                    say("(the preview window is closed; :quit leaves the REPL)\n");
                    break;
                }
                if (ev.aov >= 0 && live) live->set_aov(Aov(ev.aov));
                if (ev.orbit_dx != 0 || ev.orbit_dy != 0 || ev.zoom != 0) {
                    std::lock_guard<std::mutex> lock(repl.mu);
                    if (!repl.c) continue;
                    orbit(repl.scene, -ev.orbit_dx * 180.0 / repl.scene.width, ev.orbit_dy * 180.0 / repl.scene.height);
                    if (ev.zoom) zoom(repl.scene, std::pow(1.1, ev.zoom));
                    repl.set_entry("camera", repl.camera_text());
                    std::string e;
                    repl.restart(e);
                }
            }
        });
    }

    if (!a.positional.empty()) repl.load(a.positional[0]);
    else if (interactive) say("isfc repl: type definitions, or :help\n");

    Input in(interactive);
    if (lo.terminal) in.no_echo_between_prompts();
    std::string pending;
    size_t line_no = 0, pending_first = 1;
    while (true) {
        std::string line;
        bool interrupted = false;
        if (!in.line(!pending.empty(), line, interrupted)) break;
        if (interrupted) {
            if (g_interrupted.load() && !interactive) break; // (a script: Ctrl-C ends it)
            say("^C\n");
            pending.clear();
            continue;
        }
        line_no++;
        if (!pending.empty() && repl::continuation_is_command(line)) {
            // a command typed while an input is unfinished: the input is dropped, the command runs
            say("(the unfinished input from line %zu is dropped: it never reached the session)\n", pending_first);
            pending.clear();
        }
        if (pending.empty()) {
            std::string t = trim(line);
            if (t.empty()) continue;
            if (t[0] == ':') {
                in.remember(t);
                if (!repl.command(t)) break;
                continue;
            }
            pending_first = line_no;
        }
        pending += line + "\n";
        // an empty line ends an input that is not complete yet (its errors then show); so does a lexical
        // error no further line can mend
        if (repl::input_complete(pending) || trim(line).empty()) {
            // (without the blank lines after it: an error at its end points at its last line)
            std::string input = trim_right(pending);
            in.remember(input);
            repl.definitions(input, "<stdin>", pending_first);
            pending.clear();
        }
        if (g_interrupted.load() && !interactive) break;
    }
    if (!trim(pending).empty()) repl.definitions(trim_right(pending), "<stdin>", pending_first);

    stopping.store(true);
    if (window_thread.joinable()) window_thread.join();
    live.reset();
    window.reset();
    if (lo.terminal) {
        std::printf("\x1b[r\x1b[%d;1H\n", term_rows);
        std::fflush(stdout);
    }
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    return 0;
}

} // namespace isf::cli
