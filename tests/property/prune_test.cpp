// Pruning (isf/kernel.h, isf/spec.h, docs/renderer.md "Pruning"): the choice rules against sampled
// values, and the specialised kernels against the plain ones on random graphs and cells: under the root
// specialisation the same rAA value bit for bit; under what a cell decided, the same point and value
// kernel doubles at every sampled point of the cell (and of cells inside it), bit for bit (NaN as NaN).
// ISF_PROPERTY_SCALE=N runs N times as many cells.
#include "random_graph.hpp"
#include "support.hpp"

#include "compiler/prune.hpp"
#include "isf/spec.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <iomanip>
#include <memory>

using namespace isf;
using namespace isf::test;

namespace {


// A random affine value: shared symbols u, v, t, a private part, and sometimes a narrower hull.
isf_raa random_value(Rng& rng) {
    isf_raa x;
    double r = log_uniform(rng, 1e-4, 2);
    isf_raa_make(&x, uniform(rng, -2, 2), uniform(rng, -r, r), uniform(rng, -r, r), uniform(rng, -r, r),
                 uniform_int(rng, 0, 1) ? uniform(rng, 0, r) : 0.0);
    if (uniform_int(rng, 0, 2) == 0) {
        // a hull inside the affine range (as a product's or a square's)
        double lo, hi;
        isf_raa_range(&x, &lo, &hi);
        double a = uniform(rng, lo, hi), b = uniform(rng, lo, hi);
        x.lo = std::fmin(a, b);
        x.hi = std::fmax(a, b);
    }
    return x;
}

// A value of x at the symbols e (shared e[0..2], private ep); false when it lies outside x's hull (then
// no real value is there).
bool value_at(const isf_raa& x, const double e[3], double ep, double* v) {
    *v = x.c + x.u * e[0] + x.v * e[1] + x.t * e[2] + x.k * ep;
    if (x.lo > -INFINITY || x.hi < INFINITY) return x.lo <= *v && *v <= x.hi;
    return true;
}

} // namespace

TEST_CASE("min, max and select decide only where every value agrees", "[property][prune]") {
    Rng rng(77);
    long decided[3] = {0, 0, 0}, checked = 0;
    for (int it = 0; it < 20000 * property_scale(); it++) {
        isf_raa x = random_value(rng), y = random_value(rng);
        if (uniform_int(rng, 0, 3) == 0) y.c = x.c + uniform(rng, -1e-3, 1e-3); // near ties
        for (int is_max = 0; is_max < 2; is_max++) {
            isf_raa z;
            int c = is_max ? isf_raa_max_choice(&z, &x, &y) : isf_raa_min_choice(&z, &x, &y);
            REQUIRE((c == ISF_CHOICE_BOTH || c == ISF_CHOICE_LEFT || c == ISF_CHOICE_RIGHT));
            decided[c]++;
            // the plain rule gives the same value
            isf_raa w;
            if (is_max) isf_raa_max(&w, &x, &y);
            else isf_raa_min(&w, &x, &y);
            REQUIRE(same_raa_bits(z, w));
            if (c == ISF_CHOICE_BOTH) continue;
            REQUIRE(same_raa_bits(z, c == ISF_CHOICE_LEFT ? x : y));
            for (int s = 0; s < 32; s++) {
                double e[3] = {uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1)};
                if (s < 8)
                    for (int k = 0; k < 3; k++) e[k] = (s >> k) & 1 ? 1.0 : -1.0;
                double a, b;
                if (!value_at(x, e, uniform(rng, -1, 1), &a) || !value_at(y, e, uniform(rng, -1, 1), &b)) continue;
                // the point kernel's select: min keeps a unless b < a, max unless b > a
                bool keeps_a = is_max ? !(b > a) : !(b < a);
                checked++;
                INFO("x " << x.c << " " << x.u << " " << x.v << " " << x.t << " " << x.k << " [" << x.lo << ", " << x.hi
                          << "]\ny " << y.c << " " << y.u << " " << y.v << " " << y.t << " " << y.k << " [" << y.lo
                          << ", " << y.hi << "] a " << a << " b " << b);
                REQUIRE(keeps_a == (c == ISF_CHOICE_LEFT));
            }
        }
    }
    INFO("both " << decided[0] << ", left " << decided[1] << ", right " << decided[2] << ", samples " << checked);
    CHECK(decided[1] > 1000);
    CHECK(decided[2] > 1000);
    CHECK(checked > 10000);

    // select: a condition true or false over the whole region
    isf_raa t, f, a = random_value(rng), b = random_value(rng), z;
    isf_raa_const(&t, 1.0);
    isf_raa_const(&f, 0.0);
    CHECK(isf_raa_select_choice(&z, &t, &a, &b) == ISF_CHOICE_LEFT);
    CHECK(same_raa_bits(z, a));
    CHECK(isf_raa_select_choice(&z, &f, &a, &b) == ISF_CHOICE_RIGHT);
    CHECK(same_raa_bits(z, b));
    isf_raa u;
    isf_raa_make(&u, 0.5, 0.5, 0, 0, 0); // [0, 1]: undecided
    CHECK(isf_raa_select_choice(&z, &u, &a, &b) == ISF_CHOICE_BOTH);
}

TEST_CASE("specialised kernels compute what the plain ones do, where the choices hold", "[property][prune]") {
    Rng rng(4242);
    long cells = 0, decided_cells = 0, samples = 0, pruned_nodes = 0, all_nodes = 0, wider = 0, narrower = 0,
         stood_in = 0;
    int graphs = 30 * property_scale();
    for (int gi = 0; gi < graphs; gi++) {
        GraphGen gen(rng, 2);
        Graph g = gen.make(uniform_int(rng, 6, 8));
        // both instruction sets, and both forms of the specialised point and value kernels (straight-line;
        // the loop over the segments, which graphs of more than 400 nodes get)
        for (int combo = 0; combo < 4; combo++) {
            Jit::Cpu cpu = both_cpus[combo % 2];
            JitOptions jo;
            jo.spec_loop = combo / 2;
            INFO(cpu_name(cpu) << ", form " << jo.spec_loop);
            Kernels k = kernels(g, cpu, jo);
            if (!k.prune) { // a graph without a choice has no specialised kernels
                CHECK(prune_table(g).empty());
                jit(cpu).release(k.handle);
                continue;
            }
            REQUIRE(k.raa_spec);
            REQUIRE(k.point_spec);
            REQUIRE(k.value_spec);
            isf_prune_info info = k.prune->info();
            std::unique_ptr<isf_specs, void (*)(isf_specs*)> specs(isf_specs_create(&info, 0), isf_specs_destroy);
            REQUIRE(specs);
            std::vector<double> params = default_params(g);
            std::vector<uint8_t> decided(info.nchoices, ISF_CHOICE_BOTH);
            for (int ci = 0; ci < 200; ci++) {
                isf_raa cell[3];
                random_cell(rng, log_uniform(rng, 1e-2, 10), log_uniform(rng, 1e-6, 1.0), cell);
                inflate_for_samples(cell);
                // the root: the plain kernel's value, bit for bit
                isf_raa plain, spec;
                k.raa(cell, params.data(), &plain);
                int n = k.raa_spec(cell, params.data(), isf_specs_get(specs.get(), 0), decided.data(), &spec);
                cells++;
                INFO("graph:\n" << print_graph(g));
                REQUIRE(same_raa_bits(plain, spec));
                uint32_t id = n ? isf_specs_refine(specs.get(), 0, decided.data()) : 0;
                for (uint8_t d : decided) REQUIRE(d == ISF_CHOICE_BOTH); // (refine clears it)
                if (n) decided_cells++;
                pruned_nodes += isf_specs_live(specs.get(), id);
                all_nodes += isf_specs_live(specs.get(), 0);
                const isf_spec* s = isf_specs_get(specs.get(), id);
                // an entry made by refinement (its live nodes found within its parent's) is what the full
                // walk over the graph gives for its choices, which are canonical
                auto check_entry = [&](uint32_t eid) {
                    const isf_spec* es = isf_specs_get(specs.get(), eid);
                    std::vector<uint8_t> ch(es->choice, es->choice + info.nchoices), lv((info.nodes + 7) / 8);
                    uint32_t nl = isf_prune_live(&info, ch.data(), lv.data(), 1);
                    REQUIRE(nl == isf_specs_live(specs.get(), eid));
                    REQUIRE(std::memcmp(ch.data(), es->choice, info.nchoices) == 0);
                    REQUIRE(std::memcmp(lv.data(), es->live, lv.size()) == 0);
                };
                check_entry(id);
                {
                    // its stand-in for the output: down from the output while the node is a decided
                    // choice, to its kept operand (walked here node by node, not as spec.c does)
                    const PruneTable& t = *k.prune;
                    uint32_t want = t.output;
                    while (t.choice_of[want] >= 0 && s->choice[t.choice_of[want]] != ISF_CHOICE_BOTH) {
                        const isf_choice& ch = t.choices[size_t(t.choice_of[want])];
                        want = s->choice[t.choice_of[want]] == ISF_CHOICE_LEFT ? ch.left : ch.right;
                    }
                    REQUIRE(s->out == want);
                    REQUIRE(isf_prune_standin(&info, s->choice) == want);
                    if (want != t.output) {
                        stood_in++;
                        // it ends its segment (codegen.cpp's loop forms read it from its slot there)
                        auto next = std::upper_bound(t.seg_start.begin(), t.seg_start.end(), want);
                        REQUIRE((next == t.seg_start.end() ? info.nodes : *next) == want + 1);
                    }
                    // its segments: in order, and a segment is listed exactly where its nodes are live, up
                    // to the stand-in's segment (the loop forms compute the listed ones only, and read the
                    // surface at the stand-in)
                    REQUIRE(info.nsegments == t.seg_start.size());
                    REQUIRE(s->nsegs <= info.nsegments);
                    std::vector<uint8_t> listed(info.nsegments, 0);
                    for (uint32_t q = 0; q < s->nsegs; q++) {
                        if (q) REQUIRE(s->segs[q] > s->segs[q - 1]);
                        REQUIRE(s->segs[q] < info.nsegments);
                        listed[s->segs[q]] = 1;
                    }
                    for (uint32_t q = 0; q < info.nsegments; q++) {
                        uint32_t end = q + 1 < info.nsegments ? t.seg_start[q + 1] : info.nodes;
                        bool before = t.seg_start[q] <= want; // (the stand-in's segment, or one in front)
                        if (!before) {
                            REQUIRE(!listed[q]);
                            // behind it only the chain of decided choices is live
                            for (uint32_t i = t.seg_start[q]; i < end; i++)
                                if (s->live[i / 8] & (1u << (i % 8))) {
                                    REQUIRE(t.choice_of[i] >= 0);
                                    REQUIRE(s->choice[t.choice_of[i]] != ISF_CHOICE_BOTH);
                                }
                            continue;
                        }
                        for (uint32_t i = t.seg_start[q]; i < end; i++) {
                            bool live = s->live[i / 8] & (1u << (i % 8));
                            if (info.segment_guard[q] == ISF_NO_ARG) REQUIRE(listed[q]);
                            else REQUIRE(live == bool(listed[q]));
                        }
                    }
                }
                auto check_points = [&](const isf_raa c[3], const isf_spec* sp) {
                    for (const auto& e : cell_samples(rng, 8)) {
                        double p[3], a[4], b[4];
                        sample_point(c, e.data(), p);
                        k.point(p, params.data(), a);
                        k.point_spec(p, params.data(), sp, b);
                        samples++;
                        for (int q = 0; q < 4; q++)
                            if (!same_double(a[q], b[q]))
                                FAIL("point kernel component " << q << " at (" << p[0] << ", " << p[1] << ", " << p[2]
                                                               << "): " << a[q] << " plain, " << b[q] << " specialised");
                        double va = k.value(p, params.data()), vb = k.value_spec(p, params.data(), sp);
                        if (!same_double(va, vb)) FAIL("value kernel: " << va << " plain, " << vb << " specialised");
                    }
                };
                check_points(cell, s);
                // a cell inside: refined further from the cell's specialisation, and sound
                isf_raa sub[3];
                double e0[6];
                for (double& x : e0) x = uniform(rng, -0.5, 0.5);
                double centre[3];
                sample_point(cell, e0, centre);
                for (int i = 0; i < 3; i++) {
                    sub[i] = cell[i];
                    sub[i].c = centre[i];
                    sub[i].u *= 0.25, sub[i].v *= 0.25, sub[i].t *= 0.25, sub[i].k *= 0.25;
                    isf_raa_make(&sub[i], sub[i].c, sub[i].u, sub[i].v, sub[i].t, sub[i].k);
                }
                // the kernels see it inflated by the rounding of the samples taken from it (as the cell above)
                isf_raa subk[3] = {sub[0], sub[1], sub[2]};
                inflate_for_samples(subk);
                // the batched specialised kernel, each lane under its own specialisation (s or the root,
                // mixed): every lane the one-cell kernel's value and, for the choices live in its own
                // specialisation, its decisions; the others, refined away, give the same specialisation
                {
                    REQUIRE(k.raa_batch_spec);
                    int nl = 1 + ci % ISF_LANES;
                    isf_raa_lanes in[3], out;
                    std::vector<std::array<isf_raa, 3>> lanes;
                    std::vector<uint32_t> lane_spec;
                    isf_spec_lanes sl;
                    std::vector<uint8_t> uni((info.nodes + 7) / 8, 0);
                    for (int l = 0; l < nl; l++) {
                        std::array<isf_raa, 3> c;
                        for (int i = 0; i < 3; i++) {
                            c[size_t(i)] = l % 2 ? sub[i] : cell[i];
                            c[size_t(i)].c += 0.01 * l * (c[size_t(i)].u + c[size_t(i)].v + c[size_t(i)].t);
                            isf_raa_var(&c[size_t(i)], &c[size_t(i)]);
                            isf_raa_lane_set(&in[i], l, &c[size_t(i)]);
                        }
                        lanes.push_back(c);
                        // (every fourth batch all of one specialisation, read at its stand-in)
                        uint32_t sid = ci % 4 == 3 ? id : (ci / ISF_LANES + l) % 3 == 0 ? 0 : id;
                        lane_spec.push_back(sid);
                        const isf_spec* ls = isf_specs_get(specs.get(), sid);
                        sl.choice[l] = ls->choice;
                        for (size_t q = 0; q < uni.size(); q++) uni[q] |= ls->live[q];
                    }
                    for (int l = nl; l < ISF_LANES; l++) sl.choice[l] = sl.choice[0];
                    sl.live = uni.data();
                    // (the loop form: the union's segments, read at the output, or where every lane has
                    // one specialisation, its own list and stand-in)
                    std::vector<uint32_t> usegs(info.nsegments + 1);
                    bool one = std::all_of(lane_spec.begin(), lane_spec.end(), [&](uint32_t x) { return x == lane_spec[0]; });
                    if (one) {
                        const isf_spec* ls = isf_specs_get(specs.get(), lane_spec[0]);
                        sl.segs = ls->segs, sl.nsegs = ls->nsegs, sl.out = ls->out;
                    } else {
                        sl.nsegs = isf_prune_segs(&info, uni.data(), usegs.data());
                        sl.segs = usegs.data(), sl.out = info.output;
                    }
                    std::vector<uint8_t> dl(size_t(info.nchoices) * ISF_LANES, ISF_CHOICE_BOTH), d1(info.nchoices),
                        du(info.nchoices);
                    int nb = k.raa_batch_spec(nl, in, params.data(), &sl, dl.data(), &out);
                    int n1 = 0;
                    for (int l = 0; l < nl; l++) {
                        isf_raa want, got;
                        uint32_t sid = lane_spec[size_t(l)];
                        const isf_spec* ls = isf_specs_get(specs.get(), sid);
                        std::fill(d1.begin(), d1.end(), uint8_t(ISF_CHOICE_BOTH));
                        n1 += k.raa_spec(lanes[size_t(l)].data(), params.data(), ls, d1.data(), &want);
                        isf_raa_lane_get(&out, l, &got);
                        REQUIRE(same_raa_bits(want, got));
                        REQUIRE(same_double(want.lo, got.lo));
                        REQUIRE(same_double(want.hi, got.hi));
                        int any = 0;
                        for (uint32_t j = 0; j < info.nchoices; j++) {
                            uint8_t d = dl[size_t(j) * ISF_LANES + size_t(l)];
                            du[j] = d;
                            any |= d != ISF_CHOICE_BOTH;
                            uint32_t node = info.choices[j].node;
                            if (ls->live[node / 8] & (1u << (node % 8))) REQUIRE(d == d1[j]);
                            else REQUIRE((d == ISF_CHOICE_BOTH || sid != 0)); // (the root computes every live node)
                        }
                        if (any) REQUIRE(isf_specs_refine(specs.get(), sid, du.data()) ==
                                         isf_specs_refine(specs.get(), sid, d1.data()));
                    }
                    REQUIRE(nb >= n1);
                }
                isf_raa ps, pf;
                int n2 = k.raa_spec(subk, params.data(), s, decided.data(), &ps);
                k.raa(subk, params.data(), &pf);
                uint32_t id2 = n2 ? isf_specs_refine(specs.get(), id, decided.data()) : id;
                check_entry(id2);
                check_points(sub, isf_specs_get(specs.get(), id2));
                double lo, hi, flo, fhi;
                isf_raa_range(&ps, &lo, &hi);
                isf_raa_range(&pf, &flo, &fhi);
                for (const auto& e : cell_samples(rng, 8)) {
                    double p[3], v[4];
                    sample_point(sub, e.data(), p);
                    k.point(p, params.data(), v);
                    if (std::isnan(v[0])) continue;
                    if (!(lo <= v[0] && v[0] <= hi))
                        FAIL("the specialised rAA range [" << std::setprecision(17) << lo << ", " << hi << "] misses " << v[0]);
                }
                if (hi - lo > fhi - flo) wider++;
                if (hi - lo < fhi - flo) narrower++;
            }
            jit(cpu).release(k.handle);
        }
    }
    INFO("cells " << cells << " (" << decided_cells << " decided something, " << stood_in
                  << " read at a stand-in), samples " << samples << ", live nodes "
                  << pruned_nodes << " of " << all_nodes << "; inner cells whose specialised range is wider "
                  << wider << ", narrower " << narrower);
    CHECK(decided_cells > cells / 10);
    CHECK(pruned_nodes < all_nodes);
    CHECK(stood_in > cells / 20); // (specialisations whose surface is read at a stand-in, not the output)
    CHECK(samples > 100000);
    // A decided choice is its kept operand's value, which is what the plain rule returns wherever it
    // decides the same way again; on these cells it always did (rAA is not inclusion-monotone in
    // general, so this is measured, not proved).
    CHECK(wider == 0);
}

TEST_CASE("specialisations: canonical, shared, and bounded in memory", "[unit][prune]") {
    // min(if x < 0 then b else a, c): deciding the select leaves one arm; deciding the min leaves c
    auto fr = compile_ok("let a = length(p - [1, 0, 0]) - 0.5;\n"
                         "let b = length(p + [1, 0, 0]) - 0.5;\n"
                         "let c = length(p - [0, 3, 0]) - 0.5;\n"
                         "surface = min(if x < 0 then b else a, c);\n");
    PruneTable t = prune_table(fr->graph);
    REQUIRE(t.choices.size() == 2);
    isf_prune_info info = t.info();
    std::unique_ptr<isf_specs, void (*)(isf_specs*)> s(isf_specs_create(&info, 0), isf_specs_destroy);
    REQUIRE(s);
    CHECK(isf_specs_count(s.get()) == 1);
    uint32_t root_live = isf_specs_live(s.get(), 0);
    std::vector<uint8_t> d(2, ISF_CHOICE_BOTH);
    // choices are in node order: the select is choice 0, the min choice 1
    REQUIRE(fr->graph.nodes[t.choices[0].node].op == Op::Select);
    REQUIRE(fr->graph.nodes[t.choices[1].node].op == Op::Min);
    d[1] = ISF_CHOICE_RIGHT; // the min keeps c: the select and both arms are dead
    uint32_t only_c = isf_specs_refine(s.get(), 0, d.data());
    CHECK(only_c == 1);
    CHECK(isf_specs_live(s.get(), only_c) < root_live / 2);
    // deciding the dead select too gives the same (canonical) specialisation
    d[0] = ISF_CHOICE_LEFT;
    d[1] = ISF_CHOICE_RIGHT;
    CHECK(isf_specs_refine(s.get(), 0, d.data()) == only_c);
    d[0] = ISF_CHOICE_LEFT; // from only_c: still only c
    CHECK(isf_specs_refine(s.get(), only_c, d.data()) == only_c);
    d[0] = ISF_CHOICE_LEFT; // the select keeps b: a is dead, c and b live
    uint32_t keep_b = isf_specs_refine(s.get(), 0, d.data());
    CHECK(keep_b == 2);
    CHECK(isf_specs_live(s.get(), keep_b) < root_live);
    CHECK(isf_specs_live(s.get(), keep_b) > isf_specs_live(s.get(), only_c));
    CHECK(isf_specs_count(s.get()) == 3);
    // the same refinements again (remembered): the same entries, decided cleared, nothing added
    d[0] = ISF_CHOICE_LEFT;
    CHECK(isf_specs_refine(s.get(), 0, d.data()) == keep_b);
    CHECK((d[0] == ISF_CHOICE_BOTH && d[1] == ISF_CHOICE_BOTH));
    d[1] = ISF_CHOICE_RIGHT;
    CHECK(isf_specs_refine(s.get(), 0, d.data()) == only_c);
    d[0] = ISF_CHOICE_RIGHT; // a decision against the parent's is not taken: the parent's holds
    CHECK(isf_specs_refine(s.get(), keep_b, d.data()) == keep_b);
    CHECK(isf_specs_count(s.get()) == 3);
    // a full table keeps the parent's
    std::unique_ptr<isf_specs, void (*)(isf_specs*)> small(isf_specs_create(&info, 1), isf_specs_destroy);
    REQUIRE(small); // (the root is always there)
    d[1] = ISF_CHOICE_RIGHT;
    CHECK(isf_specs_refine(small.get(), 0, d.data()) == 0);
    CHECK(isf_specs_refused(small.get()) == 1);
    CHECK(isf_specs_count(small.get()) == 1);
    // another refiner's table (threads): an entry interned from s has s's choices and live nodes, is
    // shared when interned again, and a full table gives the root
    std::unique_ptr<isf_specs, void (*)(isf_specs*)> other(isf_specs_create(&info, 0), isf_specs_destroy);
    REQUIRE(other);
    uint32_t b2 = isf_specs_intern(other.get(), isf_specs_get(s.get(), keep_b)->choice);
    CHECK(b2 == 1);
    CHECK(isf_specs_live(other.get(), b2) == isf_specs_live(s.get(), keep_b));
    CHECK(std::memcmp(isf_specs_get(other.get(), b2)->choice, isf_specs_get(s.get(), keep_b)->choice, 2) == 0);
    CHECK(isf_specs_intern(other.get(), isf_specs_get(s.get(), keep_b)->choice) == b2);
    CHECK(isf_specs_intern(other.get(), isf_specs_get(s.get(), only_c)->choice) == 2);
    CHECK(isf_specs_intern(other.get(), isf_specs_get(s.get(), 0)->choice) == 0);
    // a choice vector that is not canonical (a dead choice decided) is made so
    uint8_t raw[2] = {ISF_CHOICE_LEFT, ISF_CHOICE_RIGHT};
    CHECK(isf_specs_intern(other.get(), raw) == 2);
    CHECK(isf_specs_intern(small.get(), raw) == 0);
    CHECK(isf_specs_refused(small.get()) == 2);
    // adopted from s (a stolen cell's): what interning its choices gives, without the walk; a full table
    // gives the root
    std::unique_ptr<isf_specs, void (*)(isf_specs*)> third(isf_specs_create(&info, 0), isf_specs_destroy);
    REQUIRE(third);
    for (uint32_t id : {only_c, keep_b, uint32_t(0), only_c}) {
        uint32_t a = isf_specs_adopt(third.get(), s.get(), id), b = isf_specs_intern(other.get(), isf_specs_get(s.get(), id)->choice);
        const isf_spec *ea = isf_specs_get(third.get(), a), *eb = isf_specs_get(other.get(), b);
        CHECK(std::memcmp(ea->choice, eb->choice, info.nchoices) == 0);
        CHECK(std::memcmp(ea->live, eb->live, (info.nodes + 7) / 8) == 0);
        CHECK(isf_specs_live(third.get(), a) == isf_specs_live(other.get(), b));
        CHECK(ea->out == eb->out);
        REQUIRE(ea->nsegs == eb->nsegs);
        CHECK(std::equal(ea->segs, ea->segs + ea->nsegs, eb->segs));
    }
    CHECK(isf_specs_count(third.get()) == 3); // (the root, only_c, keep_b: the second only_c is shared)
    CHECK(isf_specs_adopt(small.get(), s.get(), keep_b) == 0);
    CHECK(isf_specs_refused(small.get()) == 3);
}

// A graph built by hand (isf_prune_info alone): x, y, n users of x, a chain of mins over them, and a
// small branch beside it.  Every node is its own segment, guarded by itself.
namespace {
struct HandGraph {
    std::vector<uint32_t> args, guard, start;
    std::vector<isf_choice> choices;
    uint32_t nodes = 0, output = 0;
    uint32_t add(uint32_t a = ISF_NO_ARG, uint32_t b = ISF_NO_ARG, bool choice = false) {
        uint32_t i = nodes++;
        args.insert(args.end(), {a, b});
        args.resize(args.size() + ISF_NODE_ARGS - 2, ISF_NO_ARG);
        guard.push_back(i);
        start.push_back(i);
        if (choice) choices.push_back({i, a, b});
        return i;
    }
    isf_prune_info info() const {
        isf_prune_info in{};
        in.nodes = nodes, in.output = output, in.nchoices = uint32_t(choices.size());
        in.args = args.data(), in.choices = choices.data();
        in.nsegments = nodes, in.segment_guard = guard.data(), in.segment_start = start.data();
        return in;
    }
};

// entry id of s is what the full walk over the graph gives for its choices: the same canonical
// choices, live nodes, count, stand-in and segments
void check_against_walk(const isf_prune_info& info, isf_specs* s, uint32_t id) {
    const isf_spec* e = isf_specs_get(s, id);
    std::vector<uint8_t> ch(e->choice, e->choice + info.nchoices), lv((info.nodes + 7) / 8);
    uint32_t nl = isf_prune_live(&info, ch.data(), lv.data(), 1);
    REQUIRE(nl == isf_specs_live(s, id));
    REQUIRE(std::memcmp(ch.data(), e->choice, info.nchoices) == 0);
    REQUIRE(std::memcmp(lv.data(), e->live, lv.size()) == 0);
    std::vector<uint32_t> segs(info.nsegments + 1);
    uint32_t out = isf_prune_standin(&info, ch.data());
    uint32_t ns = isf_prune_cut(&info, out, segs.data(), isf_prune_segs(&info, lv.data(), segs.data()));
    REQUIRE(e->out == out);
    REQUIRE(e->nsegs == ns);
    REQUIRE(std::equal(segs.begin(), segs.begin() + ns, e->segs));
}
} // namespace

TEST_CASE("refinements: the full walk's entries, whatever the decisions", "[unit][prune]") {
    const uint32_t n = 200;
    HandGraph g;
    uint32_t x = g.add(), y = g.add();
    std::vector<uint32_t> u;
    for (uint32_t i = 0; i < n; i++) u.push_back(g.add(x));
    uint32_t chain = u[0];
    std::vector<uint32_t> mins; // choice indices of the chain's mins
    for (uint32_t i = 1; i < n; i++) {
        mins.push_back(uint32_t(g.choices.size()));
        chain = g.add(chain, u[i], true);
    }
    uint32_t v = g.add(x), w = g.add(y);
    uint32_t r_choice = uint32_t(g.choices.size());
    uint32_t r = g.add(v, w, true);
    uint32_t out_choice = uint32_t(g.choices.size());
    g.output = g.add(chain, r, true);
    isf_prune_info info = g.info();
    for (size_t bound : {size_t(0), size_t(1) << 16}) { // (a small table fills up: a parent's stays)
        INFO("bound " << bound);
        std::unique_ptr<isf_specs, void (*)(isf_specs*)> s(isf_specs_create(&info, bound), isf_specs_destroy);
        REQUIRE(s);
        std::vector<uint8_t> d(info.nchoices, ISF_CHOICE_BOTH);
        // the output keeps the small branch: x is live there through v alone
        d[out_choice] = ISF_CHOICE_RIGHT;
        uint32_t small = isf_specs_refine(s.get(), 0, d.data());
        REQUIRE(small != 0);
        check_against_walk(info, s.get(), small);
        CHECK(isf_specs_live(s.get(), small) == 6); // output, r, v, w, x, y
        // then r keeps w: v dies, and x, whose other users (the chain's) are dead
        d[r_choice] = ISF_CHOICE_RIGHT;
        uint32_t only_w = isf_specs_refine(s.get(), small, d.data());
        check_against_walk(info, s.get(), only_w);
        CHECK(isf_specs_live(s.get(), only_w) == 4); // output, r, w, y
        // from the root, more decisions than the memo of refinements holds (every min of the chain but
        // the first, each keeping the chain), and besides a decision of a choice dead after them (r)
        for (uint32_t j : mins) d[j] = ISF_CHOICE_LEFT;
        d[mins[0]] = ISF_CHOICE_BOTH;
        d[out_choice] = ISF_CHOICE_LEFT;
        d[r_choice] = ISF_CHOICE_LEFT;
        uint32_t first = isf_specs_refine(s.get(), 0, d.data());
        for (uint8_t b : d) REQUIRE(b == ISF_CHOICE_BOTH);
        check_against_walk(info, s.get(), first);
        CHECK(isf_specs_get(s.get(), first)->choice[r_choice] == ISF_CHOICE_BOTH); // (canonical)
        CHECK(isf_specs_live(s.get(), first) == (n - 1) + 3 + 1); // the chain, u0, u1, x, the output
        // and a few at a time, down the chain, each from the last
        uint32_t at = 0;
        for (uint32_t k = n - 1; k-- > 1;) {
            d[mins[k]] = ISF_CHOICE_LEFT;
            if (k % 3 == 0) d[mins[k - 1]] = ISF_CHOICE_LEFT;
            if (k == n - 2) d[out_choice] = ISF_CHOICE_LEFT;
            at = isf_specs_refine(s.get(), at, d.data());
            check_against_walk(info, s.get(), at);
        }
        // the first min keeps u1: u0 dies, x stays (u1 uses it)
        d[mins[0]] = ISF_CHOICE_RIGHT;
        uint32_t last = isf_specs_refine(s.get(), at, d.data());
        check_against_walk(info, s.get(), last);
        if (isf_specs_refused(s.get()) == 0) {
            CHECK(at == first);
            CHECK(isf_specs_live(s.get(), last) == (n - 1) + 2 + 1);
        } else {
            CHECK(bound != 0);
        }
    }
}
