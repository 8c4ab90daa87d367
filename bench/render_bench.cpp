// Wall time of the progressive renderer against the ray caster, per file, in one run: median of N
// renders each (the kernels compiled once, outside the timing), iterations, and the renderer's peak
// memory.  Usage: render_bench [--runs N] [--width W --height H] [--threads N] [--no-refine] FILE.isf...
#include "compiler/frontend.hpp"
#include "compiler/jit.hpp"
#include "compiler/scene_render.hpp"

#include "isf/noise.h"
#include "isf/render.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

int main(int argc, char** argv) {
    int runs = 5, W = 800, H = 600, threads = 0; // --threads (0: one a core)
    std::vector<std::string> files;
    for (int i = 1; i < argc; i++) {
        if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--width") && i + 1 < argc) W = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--height") && i + 1 < argc) H = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--no-refine")) isf_noise_set_refinement(0);
        else files.push_back(argv[i]);
    }
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    std::printf("%d x %d, median of %d runs\n", W, H, runs);
    std::printf("%-26s | %10s %10s %9s | %10s %10s %9s | %6s\n", "file", "prog s", "iterations", "prog MiB", "raycast s",
                "rays", "ray MiB", "ratio");
    for (const std::string& f : files) {
        std::ifstream in(f);
        std::stringstream ss;
        ss << in.rdbuf();
        auto fr = isf::compile_source(f, ss.str());
        if (!fr->ok) {
            std::fputs(fr->messages().c_str(), stderr);
            continue;
        }
        isf::Kernels k;
        if (!jit->compile(fr->graph, k, err)) {
            std::fprintf(stderr, "%s\n", err.c_str());
            return 1;
        }
        std::vector<double> params;
        params = fr->graph.kernel_param_array();
        isf_view v = isf::view_of(fr->scene, W, H);
        isf_shading s = isf::shading_of(fr->scene);
        isf_bounds b = isf::bounds_of(fr->scene);
        isf_kernels surf = kernels_c(k, params);
        double t[2];
        uint64_t iters[2];
        double mib[2];
        for (int m = 0; m < 2; m++) {
            std::vector<double> secs;
            for (int r = 0; r < runs; r++) {
                isf_render_options o;
                isf_render_options_default(&o);
                o.threads = threads;
                o.method = m ? ISF_METHOD_RAYCAST : ISF_METHOD_PROGRESSIVE;
                auto t0 = std::chrono::steady_clock::now();
                char e[256];
                isf_renderer* rr = isf_renderer_create(&v, &s, &b, &surf, &o, e, sizeof e);
                if (!rr) {
                    std::fprintf(stderr, "%s\n", e);
                    return 1;
                }
                while (!isf_renderer_step(rr, 0, 0)) {
                }
                secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                isf_stats st;
                isf_renderer_stats(rr, &st);
                iters[m] = st.iterations;
                mib[m] = st.memory_bytes / 1048576.0;
                isf_renderer_destroy(rr);
            }
            t[m] = median(secs);
        }
        std::printf("%-26s | %10.3f %10llu %9.1f | %10.3f %10llu %9.1f | %6.2f\n", f.c_str(), t[0], (unsigned long long)iters[0],
                    mib[0], t[1], (unsigned long long)iters[1], mib[1], t[1] / t[0]);
        std::fflush(stdout);
        jit->release(k.handle);
    }
    return 0;
}
