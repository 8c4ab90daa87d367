// Edit-to-image latency of the live preview (BENCHMARKS.md, "Preview latency"), in process: for each
// file, what happens after an edit — the frontend and the JIT compile the surface, the renderer
// is made and steps — timed to two moments:
//   first frame: 64 iterations and a snapshot (what isfc preview and isfc repl show first);
//   1 % frame:   the first state whose coverage error against the exact reference (the reference
//                renderer, one ray per pixel, computed once beforehand) is at most 1 %;
// and the complete render.  The renderer steps in slices of 2 ms; after each, a snapshot is compared
// with the reference outside the timing (so the 1 % figure is accurate to one slice).  Median of
// --runs runs.  Usage: edit_latency [--runs N] [--width W --height H] FILE.isf...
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
    std::printf("| scene | compile ms | first frame ms | 1 %% coverage error ms | complete ms | final coverage error %% |\n");
    std::printf("| --- | ---: | ---: | ---: | ---: | ---: |\n");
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
            for (auto& p : fr->graph.params) params.push_back(p.value);
            params.push_back(0);
            isf_view v = isf::view_of(fr->scene, W, H);
            isf_shading s = isf::shading_of(fr->scene);
            isf_bounds b = isf::bounds_of(fr->scene);
            isf_surface surf{k.point, k.raa, params.data(), int(params.size()), k.value};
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
            isf_renderer* rr = isf_renderer_create(&v, &s, &b, &surf, &o, e, sizeof e);
            if (!rr) {
                std::fprintf(stderr, "%s\n", e);
                return 1;
            }
            isf_image img{rgb.data(), depth.data(), nullptr, nullptr, nullptr};
            bool done = isf_renderer_step(rr, 64, 0);
            isf_renderer_snapshot(rr, &img);
            auto t2 = Clock::now();
            double elapsed = ms(t0, t2); // compile, create, 64 iterations, snapshot
            double one = -1;
            isf_metrics m;
            auto check = [&] {
                isf_compare_images(W, H, rgb.data(), depth.data(), ref_rgb.data(), ref_depth.data(), pixel_angle, &m);
                if (one < 0 && m.coverage_error <= 1.0) one = elapsed;
            };
            check();
            while (!done) {
                auto a = Clock::now();
                done = isf_renderer_step(rr, 0, 0.002);
                isf_renderer_snapshot(rr, &img);
                elapsed += ms(a, Clock::now());
                check(); // (not timed)
            }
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
        std::printf("| %s | %.0f | %.0f | %s | %.0f | %.2f |\n", name.c_str(), median(t_compile), median(t_first), one_s,
                    median(t_done), median(final_err));
        std::fflush(stdout);
    }
    return 0;
}
