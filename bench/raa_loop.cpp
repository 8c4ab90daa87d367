// A loop of rAA evaluations for instruction counts (valgrind --tool=callgrind build/bench/raa_loop FILE.isf):
// 4096 cells of radius 0.03 in [-1.5, 1.5]^3, 10 passes, 7 times; prints the fastest pass's ns per evaluation.
// Only the kernel ABI is used, so the same source builds against an older tree (BENCHMARKS.md, "Ranges").
#include "compiler/frontend.hpp"
#include "compiler/jit.hpp"
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>
int main(int argc, char** argv) {
    std::string err;
    auto jit = isf::Jit::create(err);
    for (int fi = 1; fi < argc; fi++) {
        std::ifstream in(argv[fi]); std::stringstream ss; ss << in.rdbuf();
        auto fr = isf::compile_source(argv[fi], ss.str());
        isf::Kernels k; jit->compile(fr->graph, k, err);
        std::vector<double> params = fr->graph.kernel_param_array();
        std::mt19937_64 rng(1); std::uniform_real_distribution<double> u(-1.5, 1.5);
        const int N = 4096; std::vector<isf_raa> cells(3 * N);
        for (int i = 0; i < 3 * N; i++) { std::memset(&cells[i], 0, sizeof(isf_raa)); cells[i].c = u(rng); }
        for (int i = 0; i < N; i++) { cells[3*i].u = 0.03; cells[3*i+1].v = 0.03; cells[3*i+2].t = 0.03; cells[3*i].k = 0.001; }
        double best = 1e9; double sink = 0;
        for (int rep = 0; rep < 7; rep++) {
            auto t0 = std::chrono::steady_clock::now();
            for (int pass = 0; pass < 10; pass++)
                for (int i = 0; i < N; i++) { isf_raa z; k.raa(&cells[3*i], params.data(), &z); sink += z.c; }
            double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() / (10.0 * N);
            if (ns < best) best = ns;
        }
        std::printf("%-30s %9.1f ns an evaluation (the fastest of 7 times 10 passes)\n", argv[fi], best);
        if (sink == 1.2345e-300) std::puts(""); // (keeps the results live)
    }
}
