// Run time against error (bench/run): per scene, the reference render once, then the progressive
// renderer's error at the paper's snapshot points (5000, 10000, 15000, 28000, 66000 iterations, and
// more in between) and at completion, and the ray caster's at several accuracy settings, each a
// (seconds, error) point; CSV, a PNG plot per scene, and a summary of the time each method takes to
// reach 5 %, 1 % and 0.1 % coverage error.  `--scaling` measures time and memory against image size
// and octave count instead.
//
// Timing: every point is the median over --runs renders (the kernels compiled anew each run, and the
// compile time reported apart); a render's time runs from the renderer's creation (which derives the
// depth planes) through its steps and, at each point, the rendering of the queued cells that no
// snapshot has shown yet (the progressive renderer shades its inner cells when an image needs them);
// resolving the image into buffers and measuring its error are excluded.  The renders are
// deterministic (one thread), so the error of a point is the same in every run.
#include "compiler/frontend.hpp"
#include "compiler/jit.hpp"
#include "compiler/scene_render.hpp"
#include "image_io.hpp"
#include "lang/vm.hpp"
#include "plot.hpp"

#include "isf/metrics.h"
#include "isf/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
double secs(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double median(std::vector<double> v) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

bool read_text(const std::string& path, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return false;
    std::stringstream ss;
    ss << in.rdbuf();
    out = ss.str();
    return true;
}

bool exists(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
}

struct Options {
    bool quick = false, scaling = false;
    int runs = 5;
    int width = 0, height = 0; // 0: the scene's own
    std::string out = "bench-out", models, root;
    std::vector<std::string> scenes; // given on the command line (else the fixed set)
    std::vector<double> lods;        // --lod E (repeatable): the progressive renderer under a level of detail too
};

// A scene: a name, its isf source (a .vm model is translated), and a note on where it comes from.
struct SceneSource {
    std::string name, path, text;
};

// The compiled surface and everything a renderer needs, at the size asked.
struct Setup {
    std::unique_ptr<isf::FrontendResult> fr;
    isf::Kernels k;
    std::vector<double> params;
    isf_view view{};
    isf_shading shade{};
    isf_bounds bounds{};
    double compile_s = 0;
};

isf::Jit* g_jit = nullptr;

bool set_up(const SceneSource& s, const Options& o, Setup& out) {
    auto t0 = Clock::now();
    out.fr = isf::compile_source(s.path, s.text);
    if (!out.fr->ok) {
        std::fputs(out.fr->messages().c_str(), stderr);
        return false;
    }
    std::string err;
    if (!g_jit->compile(out.fr->graph, out.k, err)) {
        std::fprintf(stderr, "%s: %s\n", s.path.c_str(), err.c_str());
        return false;
    }
    out.compile_s = secs(t0, Clock::now());
    out.params.clear();
    out.params = out.fr->graph.kernel_param_array();
    const isf::Scene& sc = out.fr->scene;
    out.view = isf::view_of(sc, o.width, o.height);
    out.shade = isf::shading_of(sc);
    out.bounds = isf::bounds_of(sc);
    return true;
}

void tear_down(Setup& s) {
    if (s.k.handle) g_jit->release(s.k.handle);
    s.k = {};
}

int g_threads = 0; // --threads (0: one a core, the renderer's default)

isf_renderer* make_renderer(const Setup& s, const isf_render_options& ro0) {
    isf_kernels surf = kernels_c(s.k, s.params);
    char err[256];
    isf_render_options ro = ro0;
    ro.threads = g_threads;
    isf_renderer* r = isf_renderer_create(&s.view, &s.shade, &s.bounds, &surf, &ro, err, sizeof err);
    if (!r) std::fprintf(stderr, "cannot create a renderer: %s\n", err);
    return r;
}

struct Image {
    std::vector<float> rgb, depth;
};

Image snapshot(isf_renderer* r, int w, int h) {
    Image im;
    im.rgb.assign(size_t(3) * w * h, 0);
    im.depth.assign(size_t(w) * h, 0);
    isf_image out{im.rgb.data(), im.depth.data(), nullptr, nullptr, nullptr};
    isf_renderer_snapshot(r, &out);
    return im;
}

// One (seconds, error) point of a method.
struct Point {
    std::string method, setting;
    uint64_t iterations = 0;
    double seconds = 0; // median over the runs
    isf_metrics m{};
};

// Renders with `ro` `runs` times, stopping at each of the iteration counts `at` (and at completion);
// the error at each stop (from the first run) and the median time to reach it.
std::vector<Point> measure(const SceneSource& sc, const Options& o, const isf_render_options& ro, const std::vector<uint64_t>& at,
                           const Image& ref, double pixel_angle, const std::string& method, const std::string& setting,
                           std::vector<double>* compile_times) {
    std::vector<Point> pts;
    std::vector<std::vector<double>> times;
    for (int run = 0; run < o.runs; run++) {
        Setup s;
        if (!set_up(sc, o, s)) return {};
        if (compile_times) compile_times->push_back(s.compile_s);
        int w = s.view.width, h = s.view.height;
        double elapsed = 0;
        auto t0 = Clock::now();
        isf_renderer* r = make_renderer(s, ro);
        if (!r) return {};
        elapsed += secs(t0, Clock::now());
        size_t stop = 0;
        bool done = false;
        uint64_t iters = 0;
        while (!done) {
            uint64_t target = stop < at.size() ? at[stop] : 0;
            auto t1 = Clock::now();
            done = isf_renderer_step(r, target ? target - iters : 0, 0) != 0;
            elapsed += secs(t1, Clock::now());
            isf_stats st;
            isf_renderer_stats(r, &st);
            iters = st.iterations;
            if (!done && target && iters < target) continue;
            // the image at this point is part of the work: a snapshot renders the queued cells not
            // shown yet (timed, every run; one with no buffers does that alone), then the image is
            // resolved into buffers for the measurement (not timed, as before)
            auto t2 = Clock::now();
            isf_image none{nullptr, nullptr, nullptr, nullptr, nullptr};
            isf_renderer_snapshot(r, &none);
            elapsed += secs(t2, Clock::now());
            if (stop >= times.size()) times.emplace_back();
            times[stop].push_back(elapsed);
            if (run == 0) {
                Image im = snapshot(r, w, h);
                Point p;
                p.method = method;
                p.setting = done ? setting + (setting.empty() ? "" : " ") + "complete" : setting;
                p.iterations = iters;
                isf_compare_images(w, h, im.rgb.data(), im.depth.data(), ref.rgb.data(), ref.depth.data(), pixel_angle, &p.m);
                pts.push_back(p);
            }
            stop++;
            if (stop > at.size()) break;
        }
        isf_renderer_destroy(r);
        tear_down(s);
    }
    for (size_t i = 0; i < pts.size() && i < times.size(); i++) pts[i].seconds = median(times[i]);
    return pts;
}

std::string csv_row(const std::string& scene, const Point& p) {
    char buf[512];
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%llu,%.6f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", scene.c_str(), p.method.c_str(),
                  p.setting.c_str(), (unsigned long long)p.iterations, p.seconds, p.m.coverage_error, p.m.dilation_px,
                  p.m.erosion_px, p.m.depth_mean, p.m.depth_p95, p.m.depth_max, p.m.rmse, p.m.psnr);
    return buf;
}

// The first time at which a method's error is at most `limit` (NaN when never).
double time_to(const std::vector<Point>& pts, const std::string& method, double limit) {
    for (const Point& p : pts)
        if (p.method == method && p.m.coverage_error <= limit) return p.seconds;
    return NAN;
}

std::string fmt_time(double s) {
    if (!std::isfinite(s)) return "-";
    char buf[32];
    if (s < 1) std::snprintf(buf, sizeof buf, "%.1f ms", s * 1e3);
    else std::snprintf(buf, sizeof buf, "%.2f s", s);
    return buf;
}

// Coverage error and RMSE against time, side by side, into one PNG.
std::string plot_scene(const std::string& path, const std::string& scene, const std::vector<Point>& pts) {
    std::map<std::string, isf::plot::Series> by[2];
    std::vector<std::string> order;
    for (const Point& p : pts) {
        std::string key = p.method == "raycast" && p.setting.find("tolerance") != std::string::npos ? "raycast, by tolerance" : p.method;
        if (std::find(order.begin(), order.end(), key) == order.end()) order.push_back(key);
        for (int c = 0; c < 2; c++) {
            auto& s = by[c][key];
            s.name = key;
            s.x.push_back(p.seconds);
            // 0 has no place on a log axis: drawn at the chart's floor
            s.y.push_back(c == 0 ? std::max(p.m.coverage_error, 1e-3) : std::max(p.m.rmse, 1e-5));
        }
    }
    std::vector<float> img[2];
    int w = 760, h = 520;
    for (int c = 0; c < 2; c++) {
        isf::plot::Chart ch;
        ch.width = w, ch.height = h;
        ch.title = scene + (c == 0 ? ": coverage error" : ": shaded RMSE");
        ch.xlabel = "seconds";
        ch.ylabel = c == 0 ? "coverage error (%; 0 drawn at 0.001)" : "RMSE";
        for (const std::string& k : order) ch.series.push_back(by[c][k]);
        if (c == 0) ch.hlines = {{5, "5 %"}, {1, "1 %"}, {0.1, "0.1 %"}};
        img[c] = isf::plot::render(ch);
    }
    std::vector<float> both(size_t(2 * w) * h * 3);
    for (int j = 0; j < h; j++)
        for (int c = 0; c < 2; c++)
            std::copy(img[c].begin() + size_t(j) * w * 3, img[c].begin() + size_t(j + 1) * w * 3,
                      both.begin() + (size_t(j) * 2 * w + size_t(c) * w) * 3);
    return isf::write_image(path, 2 * w, h, 3, both.data());
}

// The iteration counts at which the progressive renderer is measured: the paper's fig. 4 points and a
// geometric series around them.
std::vector<uint64_t> progressive_stops() {
    std::set<uint64_t> s = {5000, 10000, 15000, 28000, 66000};
    for (double n = 50; n < 5e7; n *= 1.6) s.insert(uint64_t(n));
    return {s.begin(), s.end()};
}

int bench_scene(const SceneSource& sc, const Options& o, std::string& csv, std::string& summary) {
    Setup s;
    if (!set_up(sc, o, s)) return 1;
    int w = s.view.width, h = s.view.height;
    isf_render_options ro;
    isf_render_options_default(&ro);
    ro.method = ISF_METHOD_REFERENCE;
    auto t0 = Clock::now();
    isf_renderer* r = make_renderer(s, ro);
    if (!r) return 1;
    while (!isf_renderer_step(r, 0, 0)) {
    }
    double ref_s = secs(t0, Clock::now());
    Image ref = snapshot(r, w, h);
    double angle = 0;
    for (int i = 0; i < 3; i++) angle += isf_renderer_camera(r)->pu[i] * isf_renderer_camera(r)->pu[i];
    angle = std::sqrt(angle);
    isf_renderer_destroy(r);
    bool has_lod = s.k.lod;
    tear_down(s);
    std::fprintf(stderr, "%s: %d x %d, reference %.2f s\n", sc.name.c_str(), w, h, ref_s);

    std::vector<Point> pts;
    std::vector<double> compile_times;
    isf_render_options_default(&ro);
    for (const Point& p : measure(sc, o, ro, progressive_stops(), ref, angle, "progressive", "", &compile_times)) pts.push_back(p);
    // the same with the leaves of refine_leaves 1: no ray test at silhouettes (faster where ranges are
    // loose, a dilated silhouette)
    ro.refine_leaves = 1;
    for (const Point& p : measure(sc, o, ro, progressive_stops(), ref, angle, "progressive-1", "", nullptr)) pts.push_back(p);
    isf_render_options_default(&ro);
    // under a level of detail (where the surface has fractal sums that take one), against the exact
    // reference: what the level of detail costs in accuracy, beside what it saves in time
    std::vector<std::string> lod_methods;
    for (double e : has_lod ? o.lods : std::vector<double>{}) {
        char name[64];
        std::snprintf(name, sizeof name, "progressive-lod%g", e);
        lod_methods.push_back(name);
        ro.lod = e;
        for (const Point& p : measure(sc, o, ro, progressive_stops(), ref, angle, name, "", nullptr)) pts.push_back(p);
    }
    isf_render_options_default(&ro);
    // the ray caster at its default tolerance, with partial images (every tenth of the rays), then at
    // other tolerances to completion
    std::vector<uint64_t> tenths;
    for (int k = 1; k < 10; k++) tenths.push_back(uint64_t(w) * h * k / 10);
    ro.method = ISF_METHOD_RAYCAST;
    for (const Point& p : measure(sc, o, ro, tenths, ref, angle, "raycast", "", nullptr)) pts.push_back(p);
    for (double tol : o.quick ? std::vector<double>{1.0, 1.0 / 64} : std::vector<double>{4.0, 1.0, 1.0 / 64}) {
        ro.ray_tolerance = tol;
        char setting[64];
        std::snprintf(setting, sizeof setting, "tolerance %g", tol);
        for (const Point& p : measure(sc, o, ro, {}, ref, angle, "raycast", setting, nullptr)) pts.push_back(p);
    }
    for (const Point& p : pts) csv += csv_row(sc.name, p);
    std::string e = plot_scene(o.out + "/" + sc.name + ".png", sc.name, pts);
    if (!e.empty()) std::fprintf(stderr, "%s\n", e.c_str());

    const Point* prog_end = nullptr;
    const Point* ray_end = nullptr;
    for (const Point& p : pts) {
        if (p.method == "progressive") prog_end = &p; // the last point: completion
        if (p.method == "raycast" && p.setting == "complete") ray_end = &p;
    }
    char line[1024];
    double jit = median(compile_times);
    std::vector<std::string> methods = {"progressive", "progressive-1"};
    methods.insert(methods.end(), lod_methods.begin(), lod_methods.end());
    methods.push_back("raycast");
    for (const std::string& m : methods) {
        const Point* end = nullptr;
        for (const Point& p : pts)
            if (p.method == m && (p.method != "raycast" || p.setting == "complete")) end = &p;
        if (!end) continue;
        std::snprintf(line, sizeof line, "%-22s %-13s %9s %9s %9s %10s | %7.3g %% %6.3g px %7.3g fp %8.3g\n", sc.name.c_str(), m.c_str(),
                      fmt_time(time_to(pts, m, 5)).c_str(), fmt_time(time_to(pts, m, 1)).c_str(),
                      fmt_time(time_to(pts, m, 0.1)).c_str(), fmt_time(end->seconds).c_str(), end->m.coverage_error,
                      end->m.dilation_px, end->m.depth_mean, end->m.rmse);
        summary += line;
    }
    // when the progressive renderer first reaches the ray caster's final coverage error, and how much sooner
    if (prog_end && ray_end) {
        double t = time_to(pts, "progressive", ray_end->m.coverage_error);
        std::string when = std::isfinite(t) ? fmt_time(t) + ", " + std::to_string(ray_end->seconds / t).substr(0, 5) + "x sooner"
                                            : "never";
        std::snprintf(line, sizeof line, "%-22s JIT %.1f ms; reference %.2f s; progressive reaches the ray caster's final coverage error (%.3g %%): %s\n",
                      sc.name.c_str(), jit * 1e3, ref_s, ray_end->m.coverage_error, when.c_str());
        summary += line;
    }
    return 0;
}

// ---- scaling ----

int bench_scaling(const Options& o, const std::string& root, std::string& csv) {
    std::string fig4;
    if (!read_text(root + "/examples/paper/fig4_perlin1.isf", fig4)) {
        std::fprintf(stderr, "cannot read examples/paper/fig4_perlin1.isf under %s\n", root.c_str());
        return 1;
    }
    std::vector<std::pair<int, int>> sizes = {{200, 150}, {400, 300}, {800, 600}, {1600, 1200}};
    if (o.quick) sizes = {{200, 150}, {400, 300}};
    csv += "what,width,height,octaves,method,iterations,seconds,memory_bytes,peak_queue\n";
    auto one = [&](const SceneSource& sc, int w, int h, int octaves, int method, std::vector<double>& xs, std::vector<double>& ts) {
        Options so = o;
        so.width = w, so.height = h;
        std::vector<double> times;
        isf_stats st{};
        for (int run = 0; run < o.runs; run++) {
            Setup s;
            if (!set_up(sc, so, s)) return;
            isf_render_options ro;
            isf_render_options_default(&ro);
            ro.method = method;
            auto t0 = Clock::now();
            isf_renderer* r = make_renderer(s, ro);
            if (!r) return;
            while (!isf_renderer_step(r, 0, 0)) {
            }
            times.push_back(secs(t0, Clock::now()));
            isf_renderer_stats(r, &st);
            isf_renderer_destroy(r);
            tear_down(s);
        }
        double t = median(times);
        char row[256];
        std::snprintf(row, sizeof row, "%s,%d,%d,%d,%s,%llu,%.6f,%llu,%llu\n", octaves ? "octaves" : "size", w, h, octaves,
                      method == ISF_METHOD_RAYCAST ? "raycast" : "progressive", (unsigned long long)st.iterations, t,
                      (unsigned long long)st.memory_bytes, (unsigned long long)st.peak_queue);
        csv += row;
        std::printf("  %-7s %4d x %-4d %2d oct  %-11s %10llu it  %8.3f s  %8.1f MiB\n", octaves ? "octaves" : "size", w, h, octaves,
                    method == ISF_METHOD_RAYCAST ? "raycast" : "progressive", (unsigned long long)st.iterations, t,
                    st.memory_bytes / 1048576.0);
        std::fflush(stdout);
        xs.push_back(octaves ? double(octaves) : double(w) * h);
        ts.push_back(t);
    };
    // the exponent a of time = c * x^a, by least squares in log-log
    auto slope = [](const std::vector<double>& x, const std::vector<double>& y) {
        double n = double(x.size()), sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (size_t i = 0; i < x.size(); i++) {
            double lx = std::log(x[i]), ly = std::log(y[i]);
            sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
        }
        return (n * sxy - sx * sy) / (n * sxx - sx * sx);
    };
    SceneSource s4{"fig4_perlin1", root + "/examples/paper/fig4_perlin1.isf", fig4};
    for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST}) {
        std::vector<double> xs, ts;
        for (auto [w, h] : sizes) one(s4, w, h, 0, method, xs, ts);
        std::printf("  => %s: time ~ pixels^%.2f\n", method == ISF_METHOD_RAYCAST ? "raycast" : "progressive", slope(xs, ts));
    }
    // octaves: the fig. 4 sphere with an fBm of 1 to 12 octaves (amplitude 0.2, frequency 3)
    std::vector<int> octs = o.quick ? std::vector<int>{1, 2, 4} : std::vector<int>{1, 2, 3, 4, 6, 8, 10, 12};
    for (int method : {ISF_METHOD_PROGRESSIVE, ISF_METHOD_RAYCAST}) {
        std::vector<double> xs, ts;
        for (int n : octs) {
            std::string text = "surface = length(p) - 1 - 0.2 * fbm(p * 3, " + std::to_string(n) + ", 2, 0.5);\n" +
                               "camera { eye = [0, 0, -4]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 40; }\n" +
                               "light { direction = [0.5, 0.7, -0.6]; ambient = 0.12; }\n" +
                               "bounds sphere { center = [0, 0, 0]; radius = 1.25; }\n";
            SceneSource so{"fbm" + std::to_string(n), "fbm" + std::to_string(n) + ".isf", text};
            one(so, o.quick ? 200 : 400, o.quick ? 150 : 300, n, method, xs, ts);
        }
        std::printf("  => %s: time ~ octaves^%.2f\n", method == ISF_METHOD_RAYCAST ? "raycast" : "progressive", slope(xs, ts));
    }
    return 0;
}

void usage() {
    std::fputs("usage: error_bench [--quick] [--scaling] [--runs N] [--threads N] [--out DIR] [--size WxH] [--models DIR] [--root DIR] [--lod E]... [SCENE...]\n"
               "  SCENE: a .isf or .vm file (default: the fixed set of BENCHMARKS.md)\n"
               "  --lod E: also the progressive renderer under a level of detail of E pixel footprints (the curve\n"
               "           progressive-lodE, against the exact reference), on scenes with fractal sums\n",
               stderr);
}

} // namespace

int main(int argc, char** argv) {
    Options o;
    o.root = ISF_SOURCE_DIR;
    for (int i = 1; i < argc; i++) {
        std::string a = argv[i];
        auto val = [&]() -> std::string {
            if (i + 1 >= argc) {
                usage();
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--quick") o.quick = true;
        else if (a == "--scaling") o.scaling = true;
        else if (a == "--runs") o.runs = std::max(1, std::atoi(val().c_str()));
        else if (a == "--threads") g_threads = std::max(0, std::min(64, std::atoi(val().c_str())));
        else if (a == "--out") o.out = val();
        else if (a == "--lod") {
            char* end = nullptr;
            std::string v = val();
            double e = std::strtod(v.c_str(), &end);
            if (!(end && *end == 0 && e > 0 && e <= 1e6)) {
                std::fprintf(stderr, "error_bench: '--lod' needs a number of pixel footprints above 0, not '%s'\n", v.c_str());
                return 2;
            }
            o.lods.push_back(e);
        }
        else if (a == "--models") o.models = val();
        else if (a == "--root") o.root = val();
        else if (a == "--size") {
            std::string v = val();
            if (std::sscanf(v.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width <= 0 || o.height <= 0) {
                usage();
                return 2;
            }
        } else if (a == "--help" || a == "-h") {
            usage();
            return 0;
        } else if (!a.empty() && a[0] == '-') {
            std::fprintf(stderr, "error_bench: unknown option '%s'\n", a.c_str());
            usage();
            return 2;
        } else {
            o.scenes.push_back(a);
        }
    }
    if (o.quick && !o.width) o.width = 320, o.height = 240; // the quick set: smaller images
    if (o.models.empty()) o.models = std::getenv("ISF_MODELS") ? std::getenv("ISF_MODELS") : o.root + "/../shared/models";
    ::mkdir(o.out.c_str(), 0777);
    struct stat st;
    if (::stat(o.out.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
        std::fprintf(stderr, "error_bench: cannot make the output directory '%s'\n", o.out.c_str());
        return 1;
    }
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    g_jit = jit.get();

    if (o.scaling) {
        std::string csv;
        int rc = bench_scaling(o, o.root, csv);
        std::string e = isf::write_text_file(o.out + "/scaling.csv", csv);
        if (!e.empty()) std::fprintf(stderr, "%s\n", e.c_str());
        return rc;
    }

    std::vector<std::string> files = o.scenes;
    if (files.empty()) {
        const char* quick[] = {"examples/sphere.isf", "examples/paper/fig4_perlin1.isf"};
        const char* full[] = {"examples/sphere.isf",  "examples/csg.isf",         "examples/blend.isf",
                              "examples/transforms.isf", "examples/params.isf",   "examples/gyroid.isf",
                              "examples/paper/fig4_perlin1.isf", "examples/paper/fig6_perlin2.isf",
                              "examples/paper/fig6_perlin3.isf", "examples/paper/fig7_sparse.isf",
                              "examples/paper/fig8_cellular.isf", "examples/planet/orbit.isf", "examples/planet/ground.isf"};
        if (o.quick)
            for (const char* f : quick) files.push_back(o.root + "/" + f);
        else
            for (const char* f : full) files.push_back(o.root + "/" + f);
        // the peer models (../shared/models: data, not part of the source); the quick set takes the
        // tangle cube only (the colonnade takes minutes)
        std::vector<std::string> models = {"tanglecube.vm"};
        if (!o.quick) models.insert(models.begin(), "colonnade.vm");
        for (const std::string& m : models) {
            std::string p = o.models + "/" + m;
            if (exists(p)) files.push_back(p);
            else std::fprintf(stderr, "error_bench: %s not found (--models DIR or ISF_MODELS): skipped\n", p.c_str());
        }
    }
    std::string csv = "scene,method,setting,iterations,seconds,coverage_error_pct,dilation_px,erosion_px,depth_mean_fp,depth_p95_fp,depth_max_fp,rmse,psnr\n";
    std::string summary;
    int rc = 0;
    for (const std::string& f : files) {
        SceneSource sc;
        sc.path = f;
        std::string text;
        if (!read_text(f, text)) {
            std::fprintf(stderr, "error_bench: cannot read '%s'\n", f.c_str());
            rc = 1;
            continue;
        }
        size_t slash = f.find_last_of('/'), dot = f.find_last_of('.');
        sc.name = f.substr(slash == std::string::npos ? 0 : slash + 1, dot == std::string::npos || dot < slash + 1 ? std::string::npos : dot - slash - 1);
        if (isf::is_vm_path(f)) {
            std::string e;
            if (!isf::vm_to_isf(f, text, sc.text, e)) {
                std::fputs(e.c_str(), stderr);
                rc = 1;
                continue;
            }
        } else {
            sc.text = text;
        }
        if (bench_scene(sc, o, csv, summary) != 0) rc = 1;
        std::string e = isf::write_text_file(o.out + "/results.csv", csv);
        if (!e.empty()) std::fprintf(stderr, "%s\n", e.c_str());
    }
    std::printf("median of %d runs; times include the depth planes, not the JIT (printed apart)\n", o.runs);
    std::printf("%-22s %-13s %9s %9s %9s %10s | %9s %9s %10s %8s\n", "scene", "method", "<= 5 %", "<= 1 %", "<= 0.1 %", "complete",
                "cov err", "dilation", "depth err", "RMSE");
    std::fputs(summary.c_str(), stdout);
    std::printf("CSV: %s/results.csv; plots: %s/SCENE.png\n", o.out.c_str(), o.out.c_str());
    return rc;
}
