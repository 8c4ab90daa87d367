// JIT cost against kernel speed: for each file, the compile time (front end, IR optimisation, machine
// code) and the time per evaluation of the point and rAA kernels.  Median of 5 runs.  Usage: jit_bench FILE.isf...
#include "compiler/frontend.hpp"
#include "compiler/jit.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

using clk = std::chrono::steady_clock;

static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int main(int argc, char** argv) {
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    std::printf("%-28s %6s | %9s %9s %9s | %9s %9s\n", "file", "nodes", "opt ms", "jit ms", "total ms",
                "point ns", "rAA ns");
    for (int fi = 1; fi < argc; fi++) {
        std::ifstream in(argv[fi]);
        std::stringstream ss;
        ss << in.rdbuf();
        auto fr = isf::compile_source(argv[fi], ss.str());
        if (!fr->ok) {
            std::fputs(fr->messages().c_str(), stderr);
            continue;
        }
        std::vector<double> params;
        params = fr->graph.kernel_param_array();
        {
            std::vector<double> opt_ms, jit_ms, pt_ns, raa_ns;
            for (int run = 0; run < 5; run++) {
                isf::Kernels k;
                isf::JitTimings t;
                if (!jit->compile(fr->graph, k, err, &t)) {
                    std::fprintf(stderr, "%s\n", err.c_str());
                    return 1;
                }
                opt_ms.push_back(t.build_ms + t.optimize_ms);
                jit_ms.push_back(t.codegen_ms);
                std::mt19937_64 rng(1);
                std::uniform_real_distribution<double> u(-1.5, 1.5);
                const int N = 20000;
                std::vector<double> pts(3 * N);
                for (double& v : pts) v = u(rng);
                double out[4], sink = 0;
                auto t0 = clk::now();
                for (int i = 0; i < N; i++) {
                    k.point(&pts[3 * i], params.data(), out);
                    sink += out[0];
                }
                pt_ns.push_back(std::chrono::duration<double, std::nano>(clk::now() - t0).count() / N);
                auto t1 = clk::now();
                for (int i = 0; i < N; i++) {
                    isf_raa xyz[3] = {{pts[3 * i], 0.01, 0, 0.002, 0.001},
                                      {pts[3 * i + 1], 0, 0.01, 0.003, 0.001},
                                      {pts[3 * i + 2], 0, 0, 0.02, 0.001}};
                    isf_raa r;
                    k.raa(xyz, params.data(), &r);
                    sink += r.c;
                }
                raa_ns.push_back(std::chrono::duration<double, std::nano>(clk::now() - t1).count() / N);
                jit->release(k.handle);
                if (sink == 12345.678) std::printf(" ");
            }
            std::printf("%-28s %6zu | %9.2f %9.2f %9.2f | %9.1f %9.1f\n", argv[fi], fr->graph.size(), median(opt_ms), median(jit_ms), median(opt_ms) + median(jit_ms),
                        median(pt_ns), median(raa_ns));
        }
    }
    return 0;
}
