// Ranges on blended models (BENCHMARKS.md, "Ranges"): per file, random axis-aligned boxes inside the
// scene's bounds, of half-width 1e-3 to 1e-1 of the model's size (log-uniform), and for each box
//  - the rAA kernel's range: top (no bound either side), a half-line (one side bounded) or finite;
//  - the sampled spread: the value kernel at the box's 8 corners, its centre and 55 random points;
//  - the width of plain interval arithmetic (compiler/interval.cpp) over the same box.
// Prints the fraction of top and half-line ranges, the tops where the point value at the centre is
// finite, the geometric mean of width / sampled spread (over all boxes, and over the smallest decade
// of boxes: half-width <= 1e-2 of the model), the geometric mean of width / IA width, and the fraction
// of boxes where rAA is wider than IA by more than rounding (64 ulps of the range's magnitude).  Samples outside a range would be a soundness bug: counted.
// Only the kernel ABI's range query is used (isf_raa_range), so the same source measures an older
// build too.  Usage: ranges [--boxes N] FILE.isf...
#include "compiler/frontend.hpp"
#include "compiler/interval.hpp"
#include "compiler/jit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

struct Stats {
    long boxes = 0, top = 0, half = 0, top_finite = 0, outside = 0;
    long n_all = 0, n_small = 0, n_ia = 0, wider_than_ia = 0, ia_unbounded = 0;
    double log_all = 0, log_small = 0, log_ia = 0;
};

} // namespace

int main(int argc, char** argv) {
    int boxes = 10000;
    std::vector<std::string> files;
    for (int i = 1; i < argc; i++) {
        if (!std::strcmp(argv[i], "--boxes") && i + 1 < argc) boxes = std::atoi(argv[++i]);
        else files.push_back(argv[i]);
    }
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "%s\n", err.c_str());
        return 1;
    }
    std::printf("%-20s %6s | %6s %6s %8s | %9s %9s | %8s %7s %6s | %s\n", "file", "boxes", "top%", "half%", "top@fin",
                "w/spread", "w/sp<=1e-2", "w/IA", "wider%", "IAinf", "outside");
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
        double size = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
        std::mt19937_64 rng(2026);
        std::uniform_real_distribution<double> u01(0, 1);
        Stats S;
        for (int b = 0; b < boxes; b++) {
            double rel = std::exp(std::log(1e-3) + u01(rng) * (std::log(1e-1) - std::log(1e-3)));
            double h = rel * size, c[3];
            for (int i = 0; i < 3; i++) c[i] = lo[i] + u01(rng) * (hi[i] - lo[i]);
            isf_raa xyz[3];
            std::memset(xyz, 0, sizeof xyz);
            for (int i = 0; i < 3; i++) xyz[i].c = c[i];
            xyz[0].u = h;
            xyz[1].v = h;
            xyz[2].t = h;
            isf_raa z;
            k.raa(xyz, params.data(), &z);
            double rl, rh;
            isf_raa_range(&z, &rl, &rh);
            S.boxes++;
            bool top = !(rl > -INFINITY) && !(rh < INFINITY), half = !top && !(rl > -INFINITY && rh < INFINITY);
            S.top += top;
            S.half += half;
            double smin = INFINITY, smax = -INFINITY;
            auto sample = [&](const double p[3]) {
                double v = k.value(p, params.data());
                if (std::isnan(v)) return;
                if (!(v >= rl && v <= rh)) S.outside++;
                smin = std::min(smin, v);
                smax = std::max(smax, v);
            };
            double centre_value = k.value(c, params.data());
            if (top && std::isfinite(centre_value)) S.top_finite++;
            for (int corner = 0; corner < 8; corner++) {
                double p[3];
                for (int i = 0; i < 3; i++) p[i] = c[i] + ((corner >> i) & 1 ? h : -h);
                sample(p);
            }
            sample(c);
            for (int s = 0; s < 55; s++) {
                double p[3];
                for (int i = 0; i < 3; i++) p[i] = c[i] + h * (2 * u01(rng) - 1);
                sample(p);
            }
            isf::Interval box[3];
            for (int i = 0; i < 3; i++) box[i] = {c[i] - h, c[i] + h};
            isf::Interval iv = isf::eval_interval(fr->graph, box, params.data());
            double w = rh - rl, w_ia = iv.hi - iv.lo, spread = smax - smin;
            if (!std::isfinite(w)) continue;
            if (spread > 0 && std::isfinite(spread)) {
                double l = std::log(w / spread);
                S.log_all += l;
                S.n_all++;
                if (rel <= 1e-2) {
                    S.log_small += l;
                    S.n_small++;
                }
            }
            if (!std::isfinite(w_ia)) {
                S.ia_unbounded++;
                continue;
            }
            if (w_ia > 0) {
                S.log_ia += std::log(w / w_ia);
                S.n_ia++;
                // wider beyond rounding: both round every end outward by an ulp or two
                double floor = 64 * 0x1p-52 * std::max(std::fabs(rl), std::fabs(rh)) + 1e-300;
                S.wider_than_ia += w > w_ia * (1 + 1e-6) + floor;
            }
        }
        std::string name = f.substr(f.find_last_of('/') + 1);
        if (name.size() > 4) name = name.substr(0, name.size() - 4);
        auto gm = [](double s, long n) { return n ? std::exp(s / double(n)) : NAN; };
        std::printf("%-20s %6ld | %6.2f %6.2f %8ld | %9.3g %9.3g | %8.3g %7.2f %6ld | %ld\n", name.c_str(), S.boxes,
                    100.0 * double(S.top) / double(S.boxes), 100.0 * double(S.half) / double(S.boxes), S.top_finite,
                    gm(S.log_all, S.n_all), gm(S.log_small, S.n_small), gm(S.log_ia, S.n_ia),
                    S.n_ia ? 100.0 * double(S.wider_than_ia) / double(S.n_ia) : NAN, S.ia_unbounded, S.outside);
        std::fflush(stdout);
        jit->release(k.handle);
    }
    return 0;
}
