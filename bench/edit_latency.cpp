// Edit-to-image latency of the live preview (BENCHMARKS.md, "Preview latency"), in process: for each
// file, what happens after an edit — the frontend and the JIT compile the surface, the renderer
// is made and steps — timed to two moments:
//   first frame: 64 iterations and a snapshot (what isfc preview and isfc repl show first);
//   1 % frame:   the first state whose coverage error against the exact reference (the reference
//                renderer, one ray per pixel, computed once beforehand) is at most 1 %;
// and the complete render.  Rendering is deterministic: a first, untimed pass finds the iteration
// count of the 1 % frame (comparing a snapshot with the reference every 1 % of the iterations so far,
// at least every 500), then each timed run steps straight to it and takes a snapshot there.  Median
// of --runs runs.  Usage: edit_latency [--runs N] [--width W --height H] FILE.isf...
#include "compiler/frontend.hpp"
#include "compiler/jit.hpp"
#include "compiler/scene_render.hpp"

#include "isf/metrics.h"
#include "isf/render.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

using Clock = std::chrono::steady_clock;

static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}
static double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

int main(int argc, char** argv) {
    int runs = 5, W = 800, H = 600;
    std::vector<std::string> files;
    for (int i = 1; i < argc; i++) {
        if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--width") && i + 1 < argc) W = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--height") && i + 1 < argc) H = std::atoi(argv[++i]);
        else files.push_back(argv[i]);
    }
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    std::printf("%d x %d, median of %d runs (compile = frontend + JIT)\n\n", W, H, runs);
    std::printf("| scene | compile ms | first frame ms | 1 %% coverage error ms | complete ms | 1 %% at iteration | iterations | final coverage error %% |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for (const std::string& f : files) {
        std::ifstream in(f);
        std::stringstream ss;
        ss << in.rdbuf();
        std::string text = ss.str();
        size_t n = size_t(W) * H;
        std::vector<float> ref_rgb(3 * n), ref_depth(n), rgb(3 * n), depth(n);
        double pixel_angle = 0;
        bool have_ref = false;
        std::vector<double> t_compile, t_first, t_one, t_done, final_err;
        bool one_reached = true;
        uint64_t n_one = 0; // iterations to the 1 % frame (UINT64_MAX: never)
        uint64_t total_iterations = 0;
        for (int run = 0; run < runs; run++) {
            auto t0 = Clock::now();
            auto fr = isf::compile_source(f, text);
            if (!fr->ok) {
                std::fputs(fr->messages().c_str(), stderr);
                return 1;
            }
            isf::Kernels k;
            if (!jit->compile(fr->graph, k, err)) {
                std::fprintf(stderr, "%s\n", err.c_str());
                return 1;
            }
            auto t1 = Clock::now();
            std::vector<double> params;
            params = fr->graph.kernel_param_array();
            isf_view v = isf::view_of(fr->scene, W, H);
            isf_shading s = isf::shading_of(fr->scene);
            isf_bounds b = isf::bounds_of(fr->scene);
            isf_kernels surf = kernels_c(k, params);
            char e[256];
            if (!have_ref) { // the exact reference, once (not timed)
                isf_render_options o;
                isf_render_options_default(&o);
                o.method = ISF_METHOD_REFERENCE;
                isf_renderer* rr = isf_renderer_create(&v, &s, &b, &surf, &o, e, sizeof e);
                if (!rr) {
                    std::fprintf(stderr, "%s\n", e);
                    return 1;
                }
                while (!isf_renderer_step(rr, 0, 0)) {
                }
                isf_image img{ref_rgb.data(), ref_depth.data(), nullptr, nullptr, nullptr};
                isf_renderer_snapshot(rr, &img);
                const isf_camera* cam = isf_renderer_camera(rr);
                pixel_angle = std::sqrt(cam->pu[0] * cam->pu[0] + cam->pu[1] * cam->pu[1] + cam->pu[2] * cam->pu[2]); // (as isfc render)
                isf_renderer_destroy(rr);
                have_ref = true;
            }
            isf_render_options o;
            isf_render_options_default(&o);
            isf_image img{rgb.data(), depth.data(), nullptr, nullptr, nullptr};
            isf_metrics m;
            if (n_one == 0) { // once: the iteration count at which the error first is 1 % (not timed)
                isf_renderer* rr = isf_renderer_create(&v, &s, &b, &surf, &o, e, sizeof e);
                if (!rr) {
                    std::fprintf(stderr, "%s\n", e);
                    return 1;
                }
                bool done = isf_renderer_step(rr, 64, 0);
                uint64_t it = 64;
                while (true) {
                    isf_renderer_snapshot(rr, &img);
                    isf_compare_images(W, H, rgb.data(), depth.data(), ref_rgb.data(), ref_depth.data(), pixel_angle, &m);
                    if (m.coverage_error <= 1.0 || done) break;
                    uint64_t slice = std::max<uint64_t>(500, it / 100);
                    done = isf_renderer_step(rr, slice, 0);
                    isf_stats st;
                    isf_renderer_stats(rr, &st);
                    it = st.iterations;
                }
                n_one = m.coverage_error <= 1.0 ? it : UINT64_MAX;
                isf_renderer_destroy(rr);
            }
            // timed: compile, then as a live view would: 64 iterations and a frame, on to the 1 % frame,
            // on to the end
            isf_renderer* rr = isf_renderer_create(&v, &s, &b, &surf, &o, e, sizeof e);
            if (!rr) {
                std::fprintf(stderr, "%s\n", e);
                return 1;
            }
            bool done = isf_renderer_step(rr, 64, 0);
            isf_renderer_snapshot(rr, &img);
            auto t2 = Clock::now();
            double one = -1;
            if (n_one != UINT64_MAX) {
                if (!done && n_one > 64) done = isf_renderer_step(rr, n_one - 64, 0);
                isf_renderer_snapshot(rr, &img);
                one = ms(t0, Clock::now());
            }
            while (!done) done = isf_renderer_step(rr, 0, 0);
            isf_renderer_snapshot(rr, &img);
            double elapsed = ms(t0, Clock::now());
            isf_compare_images(W, H, rgb.data(), depth.data(), ref_rgb.data(), ref_depth.data(), pixel_angle, &m);
            isf_stats fin;
            isf_renderer_stats(rr, &fin);
            total_iterations = fin.iterations;
            t_compile.push_back(ms(t0, t1));
            t_first.push_back(ms(t0, t2));
            t_done.push_back(elapsed);
            final_err.push_back(m.coverage_error);
            if (one < 0) one_reached = false;
            else t_one.push_back(one);
            isf_renderer_destroy(rr);
            jit->release(k.handle);
        }
        std::string name = f.substr(f.rfind('/') + 1);
        char one_s[64];
        if (one_reached) std::snprintf(one_s, sizeof one_s, "%.0f", median(t_one));
        else std::snprintf(one_s, sizeof one_s, "not reached");
        std::printf("| %s | %.0f | %.0f | %s | %.0f | %llu | %llu | %.2f |\n", name.c_str(), median(t_compile), median(t_first),
                    one_s, median(t_done), (unsigned long long)(one_reached ? n_one : 0), (unsigned long long)total_iterations,
                    median(final_err));
        std::fflush(stdout);
    }
    return 0;
}
