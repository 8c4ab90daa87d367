// JIT cost against kernel speed: for each file, the compile time (front end, IR optimisation, machine
// code) and the time per evaluation of the point and rAA kernels.  Median of 5 runs.  Usage: jit_bench FILE.isf...
// A surface with choices also gets the specialised kernels' times under a leaf's specialisation: the
// one the rAA kernel decides over a cell of radius 0.01 around each point (as the renderer's leaves
// have), and the value kernel's, plain and specialised.  "batch": the batched point and value kernels
// (ISF_POINT_LANES points a call), ns per point, plain / specialised (the specialisation of the batch's
// first point for all its lanes), with --point-batches (which compiles them: the compile times then
// include them).
#include "compiler/frontend.hpp"
#include "compiler/jit.hpp"
#include "compiler/prune.hpp"
#include "isf/spec.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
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
    std::printf("%-28s %6s | %9s %9s %9s | %9s %9s | %9s %9s %9s %9s %7s %6s | %11s %11s\n", "file", "nodes", "opt ms", "jit ms",
                "total ms", "point ns", "rAA ns", "value ns", "spec pt", "spec val", "spec rAA", "live", "segs",
                "batch pt", "batch val");
    isf::JitOptions jo;
    for (int fi = 1; fi < argc; fi++) {
        if (std::string(argv[fi]) == "--point-batches") {
            jo.point_batches = true;
            continue;
        }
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
            std::vector<double> opt_ms, jit_ms, pt_ns, raa_ns, val_ns, spt_ns, sval_ns, sraa_ns, bpt_ns, bval_ns, bspt_ns, bsval_ns;
            double live = 0, segs = 0;
            using ns = std::chrono::duration<double, std::nano>;
            for (int run = 0; run < 5; run++) {
                isf::Kernels k;
                isf::JitTimings t;
                if (!jit->compile(fr->graph, k, err, &t, jo)) {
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
                auto cell = [&](int i, double r, isf_raa xyz[3]) { // a sheared cell of radius ~r around point i
                    isf_raa_make(&xyz[0], pts[3 * i], r, 0, 0.2 * r, 0.1 * r);
                    isf_raa_make(&xyz[1], pts[3 * i + 1], 0, r, 0.3 * r, 0.1 * r);
                    isf_raa_make(&xyz[2], pts[3 * i + 2], 0, 0, 2 * r, 0.1 * r);
                };
                auto t0 = clk::now();
                for (int i = 0; i < N; i++) {
                    k.point(&pts[3 * i], params.data(), out);
                    sink += out[0];
                }
                pt_ns.push_back(ns(clk::now() - t0).count() / N);
                auto t1 = clk::now();
                for (int i = 0; i < N; i++) {
                    isf_raa xyz[3], r;
                    cell(i, 0.01, xyz);
                    k.raa(xyz, params.data(), &r);
                    sink += r.c;
                }
                raa_ns.push_back(ns(clk::now() - t1).count() / N);
                auto t2 = clk::now();
                for (int i = 0; i < N; i++) sink += k.value(&pts[3 * i], params.data());
                val_ns.push_back(ns(clk::now() - t2).count() / N);
                constexpr int L = ISF_POINT_LANES;
                std::vector<double> soa(3 * size_t(N)); // (the same points, ISF_POINT_LANES a batch, coordinates apart)
                for (int i = 0; i < N; i++)
                    for (int q = 0; q < 3; q++) soa[size_t((i / L) * 3 * L + q * L + i % L)] = pts[size_t(3 * i + q)];
                double bout[4 * L];
                auto t6 = clk::now();
                for (int i = 0; i + L <= N && k.point_batch; i += L) {
                    k.point_batch(&soa[size_t(3 * i)], params.data(), bout);
                    sink += bout[0];
                }
                if (k.point_batch) bpt_ns.push_back(ns(clk::now() - t6).count() / N);
                auto t7 = clk::now();
                for (int i = 0; i + L <= N && k.value_batch; i += L) {
                    k.value_batch(&soa[size_t(3 * i)], params.data(), bout);
                    sink += bout[0];
                }
                if (k.value_batch) bval_ns.push_back(ns(clk::now() - t7).count() / N);
                if (k.prune) {
                    // each point's leaf specialisation: the root's refined by the cell around it
                    const isf_prune_info* info = k.prune_view();
                    std::unique_ptr<isf_specs, void (*)(isf_specs*)> specs(isf_specs_create(info, 0), isf_specs_destroy);
                    std::vector<uint8_t> dec(info->nchoices, ISF_CHOICE_BOTH);
                    std::vector<uint32_t> id(N);
                    live = 0, segs = 0;
                    for (int i = 0; i < N; i++) {
                        isf_raa xyz[3], r;
                        cell(i, 0.01, xyz);
                        int n = k.raa_spec(xyz, params.data(), isf_specs_get(specs.get(), 0), dec.data(), &r);
                        id[size_t(i)] = n ? isf_specs_refine(specs.get(), 0, dec.data()) : 0;
                        live += isf_specs_live(specs.get(), id[size_t(i)]);
                        segs += isf_specs_get(specs.get(), id[size_t(i)])->nsegs;
                    }
                    live /= N;
                    segs /= N;
                    std::vector<const isf_spec*> sp(N);
                    for (int i = 0; i < N; i++) sp[size_t(i)] = isf_specs_get(specs.get(), id[size_t(i)]);
                    auto t3 = clk::now();
                    for (int i = 0; i < N; i++) {
                        k.point_spec(&pts[3 * i], params.data(), sp[size_t(i)], out);
                        sink += out[0];
                    }
                    spt_ns.push_back(ns(clk::now() - t3).count() / N);
                    auto t4 = clk::now();
                    for (int i = 0; i < N; i++) sink += k.value_spec(&pts[3 * i], params.data(), sp[size_t(i)]);
                    sval_ns.push_back(ns(clk::now() - t4).count() / N);
                    auto t5 = clk::now();
                    for (int i = 0; i < N; i++) {
                        isf_raa xyz[3], r;
                        cell(i, 0.005, xyz);
                        k.raa_spec(xyz, params.data(), sp[size_t(i)], dec.data(), &r);
                        std::fill(dec.begin(), dec.end(), uint8_t(ISF_CHOICE_BOTH));
                        sink += r.c;
                    }
                    sraa_ns.push_back(ns(clk::now() - t5).count() / N);
                    auto t8 = clk::now();
                    for (int i = 0; i + L <= N && k.point_batch_spec; i += L) {
                        k.point_batch_spec(&soa[size_t(3 * i)], params.data(), sp[size_t(i)], bout);
                        sink += bout[0];
                    }
                    if (k.point_batch_spec) bspt_ns.push_back(ns(clk::now() - t8).count() / N);
                    auto t9 = clk::now();
                    for (int i = 0; i + L <= N && k.value_batch_spec; i += L) {
                        k.value_batch_spec(&soa[size_t(3 * i)], params.data(), sp[size_t(i)], bout);
                        sink += bout[0];
                    }
                    if (k.value_batch_spec) bsval_ns.push_back(ns(clk::now() - t9).count() / N);
                }
                jit->release(k.handle);
                if (sink == 12345.678) std::printf(" ");
            }
            auto col = [&](const std::vector<double>& v) { // ("-" for a surface without choices)
                char b[32] = "-";
                if (!v.empty()) std::snprintf(b, sizeof b, "%.1f", median(v));
                return std::string(b);
            };
            std::string bpt = col(bpt_ns) + " / " + col(bspt_ns), bval = col(bval_ns) + " / " + col(bsval_ns);
            std::printf("%-28s %6zu | %9.2f %9.2f %9.2f | %9.1f %9.1f | %9.1f %9s %9s %9s %7.1f %6.1f | %11s %11s\n", argv[fi],
                        fr->graph.size(), median(opt_ms), median(jit_ms), median(opt_ms) + median(jit_ms), median(pt_ns),
                        median(raa_ns), median(val_ns), col(spt_ns).c_str(), col(sval_ns).c_str(), col(sraa_ns).c_str(), live,
                        segs, bpt.c_str(), bval.c_str());
        }
    }
    return 0;
}
