// isfc render: compile a scene, render it progressively (or with the ray-casting baseline), write the
// image, its AOVs, snapshots and statistics.  Every output is checked before the render starts and
// written atomically; the input is never overwritten.
#include "cli.hpp"
#include "image_io.hpp"
#include "jit.hpp"
#include "scene_render.hpp"

#include "isf/noise.h"
#include "isf/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>
#include <sys/stat.h>
#include <unistd.h>

namespace isf::cli {

namespace {

std::atomic<isf_renderer*> g_rendering{nullptr};
std::atomic<int> g_interrupted{0};

extern "C" void on_sigint(int) {
    g_interrupted.store(1);
    if (isf_renderer* r = g_rendering.load()) isf_renderer_cancel(r);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

struct Aov {
    std::string name, path;
};

// The buffers of one snapshot.
struct Frame {
    int w = 0, h = 0;
    std::vector<float> rgb, depth, normal, variance, coverage;
    void alloc(int width, int height, bool aovs) {
        w = width, h = height;
        size_t n = size_t(w) * h;
        rgb.assign(3 * n, 0);
        if (aovs) {
            depth.assign(n, 0);
            normal.assign(3 * n, 0);
            variance.assign(n, 0);
            coverage.assign(n, 0);
        }
    }
    isf_image image() {
        return {rgb.data(), depth.empty() ? nullptr : depth.data(), normal.empty() ? nullptr : normal.data(),
                variance.empty() ? nullptr : variance.data(), coverage.empty() ? nullptr : coverage.data()};
    }
};

// An AOV as written: raw floats for float formats; scaled to 0..1 for the others (aov_for_display).
std::string write_aov(const Aov& aov, const Frame& f) {
    size_t n = size_t(f.w) * f.h;
    bool raw = image_format_is_float(aov.path);
    const std::vector<float>& src = aov.name == "depth" ? f.depth : aov.name == "variance" ? f.variance
                                  : aov.name == "normal" ? f.normal : f.coverage;
    if (raw || aov.name == "coverage") return write_image(aov.path, f.w, f.h, aov.name == "normal" ? 3 : 1, src.data());
    int channels = 1;
    std::vector<float> v = aov_for_display(aov.name, n, src.data(), f.coverage.data(), channels);
    return write_image(aov.path, f.w, f.h, channels, v.data());
}

const char* method_name(int m) {
    return m == ISF_METHOD_RAYCAST ? "raycast" : m == ISF_METHOD_REFERENCE ? "reference" : "progressive";
}

std::string json_number(double v) {
    if (!std::isfinite(v)) return v > 0 ? "1e999" : (v < 0 ? "-1e999" : "null");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string stats_json(const isf_stats& s, const std::string& scene, double compile_ms, const float* curve, size_t ncurve,
                       uint64_t curve_every) {
    auto u = [](uint64_t v) { return std::to_string(v); };
    std::string j = "{\n";
    j += "  \"scene\": \"" + scene + "\",\n";
    j += "  \"method\": \"" + std::string(method_name(s.method)) + "\",\n";
    j += "  \"width\": " + std::to_string(s.width) + ",\n  \"height\": " + std::to_string(s.height) + ",\n";
    j += "  \"done\": " + std::string(s.done ? "true" : "false") + ",\n";
    j += "  \"cancelled\": " + std::string(s.cancelled ? "true" : "false") + ",\n";
    j += "  \"iterations\": " + u(s.iterations) + ",\n";
    j += "  \"seconds\": " + json_number(s.seconds) + ",\n";
    j += "  \"compile_ms\": " + json_number(compile_ms) + ",\n";
    j += "  \"cells_pushed\": " + u(s.cells_pushed) + ",\n";
    j += "  \"cells_discarded\": " + u(s.cells_discarded) + ",\n";
    j += "  \"leaves\": " + u(s.leaves) + ",\n";
    j += "  \"march_steps\": " + u(s.march_steps) + ",\n";
    j += "  \"raa_evals\": " + u(s.raa_evals) + ",\n";
    j += "  \"point_evals\": " + u(s.point_evals) + ",\n";
    j += "  \"value_evals\": " + u(s.value_evals) + ",\n";
    j += "  \"octaves_evaluated\": " + u(s.octaves_evaluated) + ",\n";
    j += "  \"octaves_skipped\": " + u(s.octaves_skipped) + ",\n";
    j += "  \"peak_queue\": " + u(s.peak_queue) + ",\n";
    j += "  \"peak_queue_bytes\": " + u(s.peak_queue_bytes) + ",\n";
    j += "  \"queue_dropped\": " + u(s.queue_dropped) + ",\n";
    j += "  \"records\": " + u(s.records) + ",\n";
    j += "  \"records_live\": " + u(s.records_live) + ",\n";
    j += "  \"compactions\": " + u(s.compactions) + ",\n";
    j += "  \"memory_bytes\": " + u(s.memory_bytes) + ",\n";
    j += "  \"cell_bytes\": " + u(s.cell_bytes) + ",\n";
    j += "  \"max_level\": " + u(s.max_level) + ",\n";
    j += "  \"max_t_level\": " + u(s.max_t_level) + ",\n";
    j += "  \"marches_cut\": " + u(s.marches_cut) + ",\n";
    j += "  \"band_leaves\": " + u(s.band_leaves) + ",\n";
    j += "  \"band_searches\": " + u(s.band_searches) + ",\n";
    j += "  \"halves_excluded\": " + u(s.halves_excluded) + ",\n";
    j += "  \"graph_nodes\": " + u(s.graph_nodes) + ",\n";
    j += "  \"live_nodes\": " + u(s.live_nodes) + ",\n";
    j += "  \"specs\": " + u(s.specs) + ",\n";
    j += "  \"spec_bytes\": " + u(s.spec_bytes) + ",\n";
    j += "  \"specs_refused\": " + u(s.specs_refused) + ",\n";
    j += "  \"threads\": " + u(uint64_t(s.threads)) + ",\n";
    j += "  \"lod\": " + json_number(s.lod) + ",\n";
    j += "  \"steals\": " + u(s.steals) + ",\n";
    j += "  \"cells_stolen\": " + u(s.cells_stolen) + ",\n";
    j += "  \"t_near\": " + json_number(s.t_near) + ",\n";
    j += "  \"t_far\": " + json_number(s.t_far);
    if (curve_every) {
        j += ",\n  \"variance_every\": " + u(curve_every) + ",\n  \"variance_curve\": [";
        for (size_t i = 0; i < ncurve; i++) j += (i ? ", " : "") + json_number(curve[i]);
        j += "]";
    }
    j += "\n}\n";
    return j;
}

} // namespace

int cmd_render(const Args& a) {
    a.only({"-o", "--width", "--height", "--method", "--max-iterations", "--time-limit", "--aov", "--snapshots", "--every",
            "--at", "--stats", "--variance-every", "--leaf-depth", "--ray-tolerance", "--param", "-q", "--quiet",
            "--all-octaves", "--no-refine", "--samples", "--refine-leaves", "--max-queue-mb", "--max-snapshots", "--no-prune", "--no-batch", "--no-band-leaves", "--threads", "--lod"});
    if (a.positional.size() != 1) usage_error("'render' takes one FILE.isf");
    if (!a.has("-o")) usage_error("'render' needs -o FILE, the image to write");
    const std::string input = a.positional[0];
    const std::string out_path = a.value("-o");
    std::string method = a.value("--method", "progressive");
    if (method != "progressive" && method != "raycast" && method != "reference")
        usage_error("'--method' is progressive, raycast or reference, not '" + method + "'");
    uint64_t samples = a.count("--samples", 1, ISF_MAX_SAMPLES);
    int threads = a.threads();
    if (a.has("--samples") && (samples == 0 || method != "reference"))
        usage_error(samples == 0 ? "'--samples' needs 1 to " + std::to_string(ISF_MAX_SAMPLES) + " samples per pixel side"
                                 : "'--samples' is for '--method reference'");
    uint64_t width = a.count("--width", 0, ISF_MAX_SIDE), height = a.count("--height", 0, ISF_MAX_SIDE);
    if ((a.has("--width") && width == 0) || (a.has("--height") && height == 0))
        usage_error("an image needs at least one pixel in each direction");
    uint64_t max_iterations = a.count("--max-iterations", 0, UINT64_MAX / 2);
    double time_limit = a.number("--time-limit", 0, 0, 1e9);
    double leaf_depth = a.number("--leaf-depth", 1.0, 0, 1e6);
    double ray_tolerance = a.number("--ray-tolerance", 1.0 / 16, 1e-6, 1e6);
    double lod = a.number("--lod", 0, 0, 1e6);
    uint64_t refine_leaves = a.count("--refine-leaves", 2, 2);
    uint64_t variance_every = a.count("--variance-every", 0, UINT64_MAX / 2);
    uint64_t queue_mb = a.count("--max-queue-mb", ISF_DEFAULT_QUEUE_BYTES >> 20, uint64_t(1) << 24);
    if (queue_mb == 0) usage_error("'--max-queue-mb' needs at least 1 MiB");
    uint64_t max_snapshots = a.count("--max-snapshots", 1000, 1000000);
    if (a.has("--max-snapshots") && max_snapshots == 0) usage_error("'--max-snapshots' needs at least 1 file");
    bool quiet = a.has("-q") || a.has("--quiet");
    isf_noise_set_octave_skipping(!a.has("--all-octaves"));
    isf_noise_set_refinement(!a.has("--no-refine"));
    std::vector<Aov> aovs;
    for (const std::string& spec : a.values("--aov")) {
        size_t eq = spec.find('=');
        std::string name = eq == std::string::npos ? spec : spec.substr(0, eq);
        if (eq == std::string::npos || eq + 1 >= spec.size())
            usage_error("'--aov' takes NAME=FILE (NAME: depth, normal, variance, coverage or all), not '" + spec + "'");
        if (name != "depth" && name != "normal" && name != "variance" && name != "coverage" && name != "all")
            usage_error("unknown AOV '" + name + "' (the AOVs are depth, normal, variance, coverage, and all: the image set)");
        std::string file = spec.substr(eq + 1);
        if (name == "all" && (file.size() < 4 || file.substr(file.size() - 4) != ".exr"))
            usage_error("'--aov all=FILE' writes an image set, an OpenEXR file: FILE must end in .exr, not '" + file + "'");
        aovs.push_back({name, spec.substr(eq + 1)});
    }
    std::string snap_dir = a.value("--snapshots");
    std::set<uint64_t> snap_at;
    uint64_t every = a.count("--every", 0, UINT64_MAX / 2);
    if (a.has("--every") && every == 0) usage_error("'--every' needs a positive number of iterations");
    for (const std::string& list : a.values("--at")) {
        size_t start = 0;
        while (start <= list.size()) {
            size_t comma = list.find(',', start);
            std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
            uint64_t n;
            if (!parse_uint(item, UINT64_MAX / 2, n) || n == 0)
                usage_error("'--at' takes positive iteration counts separated by commas, not '" + list + "'");
            snap_at.insert(n);
            if (comma == std::string::npos) break;
            start = comma + 1;
        }
    }
    if ((every || !snap_at.empty()) && snap_dir.empty()) usage_error("'--every' and '--at' need '--snapshots DIR'");
    if (!snap_dir.empty() && !every && snap_at.empty()) usage_error("'--snapshots' needs '--every N' or '--at N1,N2,...'");
    std::string stats_path = a.value("--stats");

    // every output is checked before any work, and no two are the same file
    std::set<std::string> outputs;
    auto check_out = [&](const std::string& p, bool image) {
        std::string why = image ? check_output_path(p, input) : check_output_file(p, input);
        if (!why.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
            return false;
        }
        if (!outputs.insert(p).second) {
            std::fprintf(stderr, "isfc: error: '%s' is given as two outputs\n", p.c_str());
            return false;
        }
        return true;
    };
    if (!check_out(out_path, true)) return 1;
    for (const Aov& v : aovs)
        if (!check_out(v.path, true)) return 1;
    if (!stats_path.empty() && !check_out(stats_path, false)) return 1;
    bool make_snap_dir = false;
    if (!snap_dir.empty()) {
        // a missing directory is made (before the render starts, once the scene has compiled), when
        // its parent exists and is writable
        struct stat st;
        if (::stat(snap_dir.c_str(), &st) != 0) {
            std::string parent = snap_dir;
            while (parent.size() > 1 && parent.back() == '/') parent.pop_back();
            size_t slash = parent.rfind('/');
            parent = slash == std::string::npos ? "." : slash == 0 ? "/" : parent.substr(0, slash);
            struct stat pst;
            if (::stat(parent.c_str(), &pst) != 0 || !S_ISDIR(pst.st_mode) || ::access(parent.c_str(), W_OK) != 0) {
                std::fprintf(stderr, "isfc: error: cannot make the snapshot directory '%s': '%s' is not a writable directory\n",
                             snap_dir.c_str(), parent.c_str());
                return 1;
            }
            make_snap_dir = true;
        } else if (!S_ISDIR(st.st_mode)) {
            std::fprintf(stderr, "isfc: error: the snapshot directory '%s' is not a directory\n", snap_dir.c_str());
            return 1;
        } else if (::access(snap_dir.c_str(), W_OK) != 0) {
            std::fprintf(stderr, "isfc: error: the snapshot directory '%s' is not writable\n", snap_dir.c_str());
            return 1;
        }
    }

    // compile
    auto t0 = std::chrono::steady_clock::now();
    auto fr = front(a);
    if (!fr) return 1;
    std::vector<double> params;
    if (!param_values(fr->graph, a, params)) return 1;
    std::string err;
    auto jit = Jit::create(err);
    Kernels k;
    JitOptions jo;
    jo.threads = threads; // (0: every core, as the render)
    jo.plain_raa = a.has("--no-prune"); // (a pruned render never calls them: JitOptions::plain_raa)
    if (!jit || !jit->compile(fr->graph, k, err, nullptr, jo)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    double compile_ms = ms_since(t0);
    if (make_snap_dir && ::mkdir(snap_dir.c_str(), 0777) != 0 && errno != EEXIST) {
        std::fprintf(stderr, "isfc: error: cannot make the snapshot directory '%s': %s\n", snap_dir.c_str(), std::strerror(errno));
        return 1;
    }

    // the renderer
    isf_view view = view_of(fr->scene, int(width), int(height));
    isf_render_options ro;
    isf_render_options_default(&ro);
    ro.method = method == "raycast" ? ISF_METHOD_RAYCAST : method == "reference" ? ISF_METHOD_REFERENCE : ISF_METHOD_PROGRESSIVE;
    ro.samples = int(samples);
    ro.leaf_depth = leaf_depth;
    ro.ray_tolerance = ray_tolerance;
    ro.refine_leaves = int(refine_leaves);
    ro.variance_every = variance_every;
    ro.max_queue_bytes = queue_mb << 20;
    ro.no_prune = a.has("--no-prune");
    ro.lod = lod;
    ro.no_batch = a.has("--no-batch");
    ro.no_band_leaves = a.has("--no-band-leaves");
    ro.threads = threads;
    if (a.has("--max-queue-mb")) ro.max_queue = UINT64_MAX; // the bytes alone bound it
    // through the C API, as an embedding program renders (scene_render.hpp)
    isf_renderer* r = api_renderer(k, fr->graph, params, scene_c(fr->scene, int(width), int(height)), &ro, err);
    if (!r) {
        std::fprintf(stderr, "isfc: error: cannot render %s: %s\n", input.c_str(), err.c_str());
        return 1;
    }
    // The image module loads while the render runs, when an output needs it (PFM and PNG do not).  Not
    // before the renderer exists: while dlopen loads it (0.3 s) the dynamic loader's locks are held, and
    // no thread can start (the JIT's, the refiners') nor the JIT resolve a symbol; the refiners'
    // threads are started with the renderer and kept.
    for (const std::string& p : outputs)
        if (p != stats_path && !image_written_without_module(p)) preload_image_module();
    Frame frame;
    frame.alloc(view.width, view.height, !aovs.empty());

    // steps, snapshots, progress
    g_rendering.store(r);
    auto old = std::signal(SIGINT, on_sigint);
    bool tty = isatty(2) && !quiet;
    auto start = std::chrono::steady_clock::now();
    auto last_bar = start;
    isf_stats st;
    isf_renderer_stats(r, &st);
    std::string failure;
    uint64_t snapshots = 0;
    bool snapshots_capped = false;
    auto snapshot = [&](uint64_t it, bool last) {
        // at most max_snapshots files: the last one (the final state) always
        if (!last && snapshots + 1 >= max_snapshots) {
            snapshots_capped = true;
            return;
        }
        snapshots++;
        char name[64];
        std::snprintf(name, sizeof name, "/snapshot_%09llu.png", (unsigned long long)it);
        Frame f;
        f.alloc(view.width, view.height, false);
        isf_image img = f.image();
        isf_renderer_snapshot(r, &img);
        std::string e = write_image(snap_dir + name, f.w, f.h, 3, f.rgb.data());
        if (!e.empty() && failure.empty()) failure = e;
    };
    bool done = false;
    while (!done) {
        // steps of at most 0.1 s (the progress line, Ctrl-C); no smaller by iterations than snapshots and
        // --max-iterations need: a step starts and joins the refiners' threads, and one of 4096
        // iterations cost 5 % of a sphere's time on two threads
        uint64_t chunk = uint64_t(1) << 24;
        if (max_iterations) chunk = std::min<uint64_t>(chunk, max_iterations - st.iterations);
        if (every) chunk = std::min<uint64_t>(chunk, every - st.iterations % every);
        auto next = snap_at.upper_bound(st.iterations);
        if (next != snap_at.end()) chunk = std::min<uint64_t>(chunk, *next - st.iterations);
        double slice = 0.1;
        if (time_limit > 0) slice = std::min(slice, std::max(1e-4, time_limit - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()));
        done = isf_renderer_step(r, chunk, slice);
        isf_renderer_stats(r, &st);
        bool at_snapshot = !snap_dir.empty() && ((every && st.iterations % every == 0 && st.iterations > 0) ||
                                                 snap_at.count(st.iterations));
        if (at_snapshot && !done) snapshot(st.iterations, false);
        if (st.cancelled) break;
        if (max_iterations && st.iterations >= max_iterations) break;
        double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (time_limit > 0 && elapsed >= time_limit) break;
        if (tty && std::chrono::duration<double>(std::chrono::steady_clock::now() - last_bar).count() > 0.1) {
            last_bar = std::chrono::steady_clock::now();
            if (st.method != ISF_METHOD_PROGRESSIVE)
                std::fprintf(stderr, "\r  %s  %5.1f%%  %llu rays  %.2f s   ", method.c_str(), 100.0 * st.iterations / (double(st.width) * st.height),
                             (unsigned long long)st.iterations, elapsed);
            else
                std::fprintf(stderr, "\r  progressive  %llu iterations  queue %llu  top <f> %.3g  %.2f s   ",
                             (unsigned long long)st.iterations, (unsigned long long)st.peak_queue, st.top_variance, elapsed);
        }
    }
    if (tty) std::fprintf(stderr, "\r%80s\r", "");
    if (!snap_dir.empty()) snapshot(st.iterations, true); // the final state (completion, or where it stopped)
    isf_image img = frame.image();
    isf_renderer_snapshot(r, &img);
    isf_renderer_stats(r, &st);
    g_rendering.store(nullptr);
    std::signal(SIGINT, old);

    std::string e = write_image(out_path, frame.w, frame.h, 3, frame.rgb.data());
    if (!e.empty() && failure.empty()) failure = e;
    for (const Aov& v : aovs) {
        if (v.name == "all") {
            ImageSet set;
            set.width = frame.w, set.height = frame.h;
            set.rgb = frame.rgb, set.depth = frame.depth, set.normal = frame.normal;
            set.variance = frame.variance, set.coverage = frame.coverage;
            const isf_camera* cam = isf_renderer_camera(r);
            set.pixel_angle = std::sqrt(cam->pu[0] * cam->pu[0] + cam->pu[1] * cam->pu[1] + cam->pu[2] * cam->pu[2]);
            set.method = method, set.scene = input;
            e = write_image_set(v.path, set);
        } else {
            e = write_aov(v, frame);
        }
        if (!e.empty() && failure.empty()) failure = e;
    }
    if (!stats_path.empty()) {
        size_t n = 0;
        const float* curve = isf_renderer_variance_curve(r, &n);
        e = write_text_file(stats_path, stats_json(st, input, compile_ms, curve, n, variance_every));
        if (!e.empty() && failure.empty()) failure = e;
    }
    isf_renderer_destroy(r);
    jit->release(k.handle);
    if (!failure.empty()) {
        std::fprintf(stderr, "isfc: error: %s\n", failure.c_str());
        return 1;
    }
    if (snapshots_capped)
        std::fprintf(stderr, "isfc: warning: wrote %llu snapshots, the most --max-snapshots allows (%llu); the "
                             "last one is the final state\n", (unsigned long long)snapshots, (unsigned long long)max_snapshots);
    if (st.queue_dropped)
        std::fprintf(stderr, "isfc: warning: the cell queue reached its cap (%llu cells, %.1f MiB): %llu cells were left "
                             "at the coarser level they had when rendered, so parts of the image are coarser than a "
                             "full render (--max-queue-mb M sets the cap)\n",
                     (unsigned long long)st.peak_queue, st.peak_queue_bytes / 1048576.0, (unsigned long long)st.queue_dropped);
    if (!quiet)
        std::fprintf(stderr, "isfc: wrote %s (%d x %d, %s, %llu %s, %.3f s%s)\n", out_path.c_str(), frame.w, frame.h,
                     method.c_str(), (unsigned long long)st.iterations, st.method != ISF_METHOD_PROGRESSIVE ? "rays" : "iterations",
                     st.seconds, st.done ? "" : ", stopped early: the current estimate");
    return g_interrupted.load() ? 130 : 0;
}

} // namespace isf::cli
