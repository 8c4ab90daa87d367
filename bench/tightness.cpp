// Tightness of the rAA kernel against plain interval arithmetic on the same cells, per file.
// Cells are random boxes and random sheared cells (like frustum cells) inside the scene's bounds
// (or [-1.5, 1.5]^3), of half-width 1e-3 to 1e-1; the interval box of a cell is its hull.
// Prints mean widths and the geometric mean of the width ratio rAA / IA (< 1: rAA is tighter).
// Usage: tightness [--cells N] FILE.isf...
#include "compiler/frontend.hpp"
#include "compiler/interval.hpp"
#include "compiler/jit.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

int main(int argc, char** argv) {
    int cells = 20000;
    std::vector<std::string> files;
    for (int i = 1; i < argc; i++) {
        if (!std::strcmp(argv[i], "--cells") && i + 1 < argc) cells = std::atoi(argv[++i]);
        else files.push_back(argv[i]);
    }
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    std::printf("%-30s %8s | %12s %12s | %9s %9s | %7s\n", "file", "cells", "mean rAA", "mean IA", "geo ratio", "rAA<IA",
                "IA inf");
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
        double lo[3] = {-1.5, -1.5, -1.5}, hi[3] = {1.5, 1.5, 1.5};
        const isf::Scene& sc = fr->scene;
        if (sc.bounds == isf::Scene::Bounds::Box)
            for (int i = 0; i < 3; i++) lo[i] = sc.bounds_min[i], hi[i] = sc.bounds_max[i];
        if (sc.bounds == isf::Scene::Bounds::Sphere)
            for (int i = 0; i < 3; i++) lo[i] = sc.bounds_center[i] - sc.bounds_radius, hi[i] = sc.bounds_center[i] + sc.bounds_radius;
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> u01(0, 1);
        double sum_raa = 0, sum_ia = 0, sum_log = 0;
        long n = 0, tighter = 0, ia_inf = 0;
        for (int c = 0; c < cells; c++) {
            double r = std::exp(std::log(1e-3) + u01(rng) * (std::log(1e-1) - std::log(1e-3)));
            isf_raa xyz[3];
            bool sheared = c % 2;
            for (int i = 0; i < 3; i++) {
                double ctr = lo[i] + u01(rng) * (hi[i] - lo[i]);
                xyz[i] = {ctr, 0, 0, 0, 0};
                if (!sheared) {
                    (&xyz[i].u)[i] = r;
                } else {
                    // a frustum-like cell: every coordinate moves with u, v and t, plus a private part
                    xyz[i].u = r * (u01(rng) - 0.5);
                    xyz[i].v = r * (u01(rng) - 0.5);
                    xyz[i].t = r * (u01(rng) - 0.5);
                    xyz[i].k = 0.1 * r * u01(rng);
                }
            }
            isf::Interval box[3];
            for (int i = 0; i < 3; i++) {
                double R = std::fabs(xyz[i].u) + std::fabs(xyz[i].v) + std::fabs(xyz[i].t) + xyz[i].k;
                box[i] = {xyz[i].c - R, xyz[i].c + R};
            }
            isf_raa z;
            k.raa(xyz, params.data(), &z);
            isf::Interval iv = isf::eval_interval(fr->graph, box, params.data());
            double w_raa = 2 * isf_raa_radius(&z), w_ia = iv.hi - iv.lo;
            if (!std::isfinite(w_ia)) {
                ia_inf++;
                continue;
            }
            if (!std::isfinite(w_raa) || w_ia <= 0) continue;
            sum_raa += w_raa;
            sum_ia += w_ia;
            sum_log += std::log(w_raa / w_ia);
            tighter += w_raa < w_ia;
            n++;
        }
        std::printf("%-30s %8ld | %12.5g %12.5g | %9.3f %8.1f%% | %7ld\n", f.c_str(), n, sum_raa / n, sum_ia / n,
                    std::exp(sum_log / n), 100.0 * tighter / n, ia_inf);
        jit->release(k.handle);
    }
    return 0;
}
