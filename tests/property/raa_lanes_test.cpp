// The batch forms of the rAA rules (isf/raa.h, "batches"; runtime/raa_lanes.c) against the rules one value
// at a time: every lane of a batch must hold the doubles the rule gives for that lane alone (NaN compares
// as NaN, whatever its bits; every other double bit for bit, so -0 and +0 differ), and the lanes from
// ISF_LANES_WRITTEN of the batch's size on (its size rounded up to whole vectors of 4) must be left alone
// (the noises, whose loops run the batch's lanes alone, every lane past its size).  Batches of every size
// from 1 to ISF_LANES (ragged tails), each lane of
// a different kind (ordinary, exact, informative hull, half-line, affine top with a finite hull, top,
// overflowing, straddling zero, tiny, huge), or one operand the same exact value in every lane (a param),
// for the baseline code and, where the CPU has it, AVX2.
#include <catch2/catch.hpp>

#include "isf/noise.h"
#include "isf/raa.h"
#include "isf/render.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace {

bool same_double(double a, double b) {
    if (std::isnan(a) && std::isnan(b)) return true;
    return std::memcmp(&a, &b, sizeof a) == 0;
}
bool same_raa(const isf_raa& a, const isf_raa& b) {
    return same_double(a.c, b.c) && same_double(a.u, b.u) && same_double(a.v, b.v) && same_double(a.t, b.t) &&
           same_double(a.k, b.k) && same_double(a.lo, b.lo) && same_double(a.hi, b.hi);
}
std::string text(const isf_raa& x) {
    char buf[400];
    std::snprintf(buf, sizeof buf, "{c %a, u %a, v %a, t %a, k %a, hull [%a, %a]}", x.c, x.u, x.v, x.t, x.k, x.lo, x.hi);
    return buf;
}

// A value of one of many kinds; hulls are made by the rules themselves, so they are the ones kernels see.
struct Gen {
    std::mt19937_64 rng;
    explicit Gen(uint64_t seed) : rng(seed) {}
    double uni(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
    int pick(int n) { return int(rng() % uint64_t(n)); }
    isf_raa affine(double scale, double width) {
        isf_raa x;
        isf_raa_make(&x, uni(-scale, scale), uni(-width, width), uni(-width, width), uni(-width, width), uni(0, width / 4));
        return x;
    }
    isf_raa value() {
        isf_raa x, y;
        switch (pick(14)) {
        case 0: return affine(2, 0.1);
        case 1: return affine(1e3, 1e-6);
        case 2: isf_raa_const(&x, uni(-5, 5)); return x;
        case 3: isf_raa_const(&x, 0.0); return x;
        case 4: x = affine(1, 0.5); isf_raa_square(&y, &x); return y; // a hull that knows the sign
        case 5: x = affine(3, 0.2); isf_raa_sqrt(&y, &x); return y;
        case 6: x = affine(400, 50); isf_raa_exp(&y, &x); return y; // overflow: a half-line
        case 7: x = affine(1, 0.5); isf_raa_exp(&y, &x); return y;
        case 8: isf_raa_top(&x); return x;
        case 9: isf_raa_make(&x, 1e307, 1e307, -1e307, 0, 0); return x; // near overflow
        case 10: return affine(0.1, 0.3);                               // straddles zero
        case 11: isf_raa_make(&x, uni(-1e-300, 1e-300), 1e-310, 0, 0, 0); return x;
        case 12: x = affine(1, 1); y = affine(1, 1); isf_raa_max(&x, &x, &y); return x; // max's hull
        default: x = affine(2, 2); isf_raa_abs(&y, &x); return y;
        }
    }
};

// lane i of a batch (got) against the rule alone (want) on that lane's operands
void require_same_lane(int i, const isf_raa& want, const isf_raa& got, const std::vector<isf_raa> (&in)[3]) {
    if (same_raa(want, got)) return;
    INFO("lane " << i << ": operands " << text(in[0][size_t(i)]) << ", " << text(in[1][size_t(i)]) << ", "
                 << text(in[2][size_t(i)]));
    INFO("alone " << text(want) << ", in the batch " << text(got));
    FAIL("a lane differs");
}

void fill(isf_raa_lanes& b, const std::vector<isf_raa>& v) {
    for (size_t i = 0; i < v.size(); i++) isf_raa_lane_set(&b, int(i), &v[i]);
}
// lanes past n: a pattern that no rule writes
void canary(isf_raa_lanes& b, int n) {
    isf_raa c = {-1234.5, 3.25, -7.0, 11.0, 0.125, -99.0, 99.0};
    for (int i = n; i < ISF_LANES; i++) isf_raa_lane_set(&b, i, &c);
}
bool canary_intact(const isf_raa_lanes& b, int n) {
    isf_raa c = {-1234.5, 3.25, -7.0, 11.0, 0.125, -99.0, 99.0}, x;
    for (int i = n; i < ISF_LANES; i++) {
        isf_raa_lane_get(&b, i, &x);
        if (!same_raa(x, c)) return false;
    }
    return true;
}

using Scalar = std::function<int(isf_raa*, const isf_raa*, const isf_raa*, const isf_raa*, const uint8_t*, uint8_t*)>;
using Batch = std::function<int(int, isf_raa_lanes*, const isf_raa_lanes*, const isf_raa_lanes*, const isf_raa_lanes*,
                                const uint8_t*, uint8_t*)>;
struct Op {
    std::string name;
    int arity;
    Scalar scalar;
    Batch batch;
};

#define U1(NAME)                                                                                                   \
    Op {                                                                                                           \
        #NAME, 1, [](isf_raa* z, const isf_raa* x, const isf_raa*, const isf_raa*, const uint8_t*, uint8_t*) {      \
            isf_raa_##NAME(z, x);                                                                                  \
            return 0;                                                                                              \
        },                                                                                                         \
            [](int n, isf_raa_lanes* z, const isf_raa_lanes* x, const isf_raa_lanes*, const isf_raa_lanes*,         \
               const uint8_t*, uint8_t*) {                                                                         \
                isf_raa_##NAME##_n(n, z, x);                                                                       \
                return 0;                                                                                          \
            }                                                                                                      \
    }
#define B2(NAME)                                                                                                   \
    Op {                                                                                                           \
        #NAME, 2, [](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa*, const uint8_t*, uint8_t*) {    \
            isf_raa_##NAME(z, x, y);                                                                               \
            return 0;                                                                                              \
        },                                                                                                         \
            [](int n, isf_raa_lanes* z, const isf_raa_lanes* x, const isf_raa_lanes* y, const isf_raa_lanes*,       \
               const uint8_t*, uint8_t*) {                                                                         \
                isf_raa_##NAME##_n(n, z, x, y);                                                                    \
                return 0;                                                                                          \
            }                                                                                                      \
    }
#define C1(NAME, C)                                                                                                \
    Op {                                                                                                           \
        #NAME "(" #C ")", 1,                                                                                       \
            [](isf_raa* z, const isf_raa* x, const isf_raa*, const isf_raa*, const uint8_t*, uint8_t*) {           \
                isf_raa_##NAME(z, x, C);                                                                           \
                return 0;                                                                                          \
            },                                                                                                     \
            [](int n, isf_raa_lanes* z, const isf_raa_lanes* x, const isf_raa_lanes*, const isf_raa_lanes*,         \
               const uint8_t*, uint8_t*) {                                                                         \
                isf_raa_##NAME##_n(n, z, x, C);                                                                    \
                return 0;                                                                                          \
            }                                                                                                      \
    }
#define S2(NAME)                                                                                                   \
    Op {                                                                                                           \
        #NAME "_spec", 2,                                                                                          \
            [](isf_raa* z, const isf_raa* x, const isf_raa* y, const isf_raa*, const uint8_t* st, uint8_t* dec) {  \
                return isf_raa_##NAME##_spec(z, x, y, st, dec);                                                    \
            },                                                                                                     \
            [](int n, isf_raa_lanes* z, const isf_raa_lanes* x, const isf_raa_lanes* y, const isf_raa_lanes*,       \
               const uint8_t* st, uint8_t* dec) { return isf_raa_##NAME##_spec_n(n, z, x, y, st, dec); }           \
    }

std::vector<Op> ops() {
    return {
        B2(add), B2(sub), B2(mul), B2(div), B2(pow), B2(min), B2(max), B2(lt), B2(le), B2(gt), B2(ge), B2(eq), B2(ne),
        B2(and), B2(or), U1(neg), U1(square), U1(sqrt), U1(recip), U1(exp), U1(log), U1(sin), U1(cos), U1(abs),
        U1(floor), U1(fract), U1(not), U1(var), C1(scale, 0.5), C1(scale, -3.0), C1(scale, 0.0), C1(scale, 1e300),
        C1(scale, INFINITY), C1(scale, NAN), C1(divc, 7.0), C1(divc, -0.25), C1(divc, 0.0), C1(powi, 3), C1(powi, -2),
        C1(powi, 0), S2(min), S2(max),
        Op{"select", 3,
           [](isf_raa* z, const isf_raa* c, const isf_raa* a, const isf_raa* b, const uint8_t*, uint8_t*) {
               isf_raa_select(z, c, a, b);
               return 0;
           },
           [](int n, isf_raa_lanes* z, const isf_raa_lanes* c, const isf_raa_lanes* a, const isf_raa_lanes* b,
              const uint8_t*, uint8_t*) {
               isf_raa_select_n(n, z, c, a, b);
               return 0;
           }},
        Op{"select_spec", 3,
           [](isf_raa* z, const isf_raa* c, const isf_raa* a, const isf_raa* b, const uint8_t* st, uint8_t* dec) {
               return isf_raa_select_spec(z, c, a, b, st, dec);
           },
           [](int n, isf_raa_lanes* z, const isf_raa_lanes* c, const isf_raa_lanes* a, const isf_raa_lanes* b,
              const uint8_t* st, uint8_t* dec) { return isf_raa_select_spec_n(n, z, c, a, b, st, dec); }},
    };
}

// A condition for select: a comparison's tri-state, or any value.
isf_raa condition(Gen& g) {
    isf_raa x = g.value(), y = g.value(), r;
    if (g.pick(4) == 0) return x;
    isf_raa_lt(&r, &x, &y);
    return r;
}

void check_isa(int isa) {
    Gen g(0x1a2e5 + uint64_t(isa));
    for (const Op& op : ops()) {
        for (int round = 0; round < 40; round++) {
            for (int n = 0; n <= ISF_LANES; n++) {
                std::vector<isf_raa> in[3];
                std::vector<uint8_t> state(ISF_LANES), dec_s(ISF_LANES), dec_b(ISF_LANES);
                for (int i = 0; i < n; i++) {
                    bool cond = op.name.rfind("select", 0) == 0;
                    in[0].push_back(cond ? condition(g) : g.value());
                    in[1].push_back(g.value());
                    in[2].push_back(g.value());
                    // one lane in four a copy of its neighbour: equal operands (x - x, min(x, x))
                    if (i > 0 && g.pick(4) == 0) in[1][size_t(i)] = in[0][size_t(i)];
                    state[size_t(i)] = uint8_t(g.pick(3));
                    // rounds where one operand is the same exact value in every lane, as a param is (the
                    // batch forms take a path of their own for it), once in a while with one odd lane
                    if (round % 5 == 1 || round % 5 == 2) {
                        size_t j = round % 5 == 1 ? 1 : 0;
                        isf_raa_const(&in[j][size_t(i)], round % 3 == 0 ? 0.0 : round % 3 == 1 ? 3.0 : -0.25);
                        if (round % 10 == 2 && i == n / 2) in[j][size_t(i)] = g.value();
                    }
                    dec_s[size_t(i)] = dec_b[size_t(i)] = uint8_t(7);
                }
                isf_raa_lanes b[3], z;
                for (int j = 0; j < 3; j++) {
                    canary(b[j], 0);
                    fill(b[j], in[j]);
                }
                canary(z, 0);
                int count_b = op.batch(n, &z, &b[0], &b[1], &b[2], state.data(), dec_b.data());
                int count_s = 0;
                INFO(op.name << ", batch of " << n << ", round " << round << ", isa " << isa);
                for (int i = 0; i < n; i++) {
                    isf_raa want, got;
                    count_s += op.scalar(&want, &in[0][size_t(i)], &in[1][size_t(i)], &in[2][size_t(i)], &state[size_t(i)],
                                         &dec_s[size_t(i)]);
                    isf_raa_lane_get(&z, i, &got);
                    require_same_lane(i, want, got, in);
                }
                REQUIRE(count_b == count_s);
                REQUIRE(dec_b == dec_s);
                REQUIRE(canary_intact(z, ISF_LANES_WRITTEN(n)));
            }
        }
    }
}

} // namespace

TEST_CASE("rAA batches: every lane is the rule alone, baseline code", "[property][raa][lanes]") {
    REQUIRE(isf_raa_lanes_use(ISF_LANES_BASELINE) == ISF_LANES_BASELINE);
    check_isa(ISF_LANES_BASELINE);
    isf_raa_lanes_use(ISF_LANES_AVX2); // (back to the CPU's best)
}

TEST_CASE("rAA batches: every lane is the rule alone, AVX2 code", "[property][raa][lanes]") {
    if (isf_raa_lanes_use(ISF_LANES_AVX2) != ISF_LANES_AVX2) {
        WARN("this CPU has no AVX2: only the baseline code is tested here");
        return;
    }
    check_isa(ISF_LANES_AVX2);
}

TEST_CASE("rAA batches: a lane's common case and the full rule meet", "[property][raa][lanes]") {
    // batches where every lane is ordinary (the vector path) and where one lane in the middle is top (the
    // rest of the batch stays on the vector path; the top lane takes the full rule)
    Gen g(77);
    for (int round = 0; round < 200; round++) {
        std::vector<isf_raa> x, y;
        for (int i = 0; i < ISF_LANES; i++) x.push_back(g.affine(2, 0.1)), y.push_back(g.affine(2, 0.1));
        int odd = g.pick(ISF_LANES);
        if (round % 2) isf_raa_top(&x[size_t(odd)]);
        isf_raa_lanes bx, by, z;
        fill(bx, x);
        fill(by, y);
        isf_raa_add_n(ISF_LANES, &z, &bx, &by);
        for (int i = 0; i < ISF_LANES; i++) {
            isf_raa want, got;
            isf_raa_add(&want, &x[size_t(i)], &y[size_t(i)]);
            isf_raa_lane_get(&z, i, &got);
            REQUIRE(same_raa(want, got));
            if (round % 2 && i == odd) REQUIRE(isf_raa_is_top(&got));
        }
    }
}

namespace {

// A coordinate over a cell-like region: centre anywhere from the unit box to planet scale (one in eight
// beyond 2^31 lattice cells, where the batch takes Perlin's point function lane by lane), radius from
// 1e-6 to 10 (so that octave skipping stops lanes at different octaves), a hull now and then.
isf_raa region_coordinate(Gen& g, bool plain) {
    double scale = std::pow(10.0, g.pick(8) == 0 ? g.uni(9.5, 13) : g.uni(-1, 4)), width = std::pow(10.0, g.uni(-6, 1));
    isf_raa x = g.affine(scale, width);
    if (!plain && g.pick(6) == 0) {
        isf_raa y = g.affine(scale, width), m;
        isf_raa_max(&m, &x, &y); // (a hull)
        return m;
    }
    return x;
}

// A level of detail's footprint (isf_raa_fractal_lod): none (0), one that keeps every octave, one that
// drops some everywhere, a range across a cut, one that drops them all, or any value.
isf_raa footprint(Gen& g) {
    isf_raa f;
    switch (g.pick(6)) {
    case 0: isf_raa_const(&f, 0.0); return f;
    case 1: isf_raa_const(&f, g.uni(0, 1e-6)); return f;
    case 2: isf_raa_const(&f, std::ldexp(1.0, -g.pick(10))); return f;
    case 3: {
        double c = std::ldexp(g.uni(1, 2), -g.pick(8));
        isf_raa_make(&f, c, 0.3 * c, 0, 0.2 * c, 0.05 * c);
        return f;
    }
    case 4: isf_raa_const(&f, 3.0); return f;
    default: return g.value();
    }
}

// Perlin's noise over batches (the second-order form on and off) against the rule alone: the same
// coordinates as the fractal sums' (radii from 1e-6 to 10, so lanes in and out of the second-order
// form's range in one batch; centres beyond 2^31 cells), one lane in ten any value (top, half lines).
void check_perlin_batches(int isa) {
    Gen g(0x9e11 + uint64_t(isa));
    for (int so = 1; so >= 0; so--) {
        isf_noise_set_refinement(so);
        for (int round = 0; round < 300; round++) {
            int seed = g.pick(100);
            for (int n : {1, 7, ISF_LANES}) {
                std::vector<isf_raa> in[3];
                bool plain = round % 4 == 1;
                for (int i = 0; i < n; i++)
                    for (int k = 0; k < 3; k++)
                        in[k].push_back(!plain && g.pick(10) == 0 ? g.value() : region_coordinate(g, plain));
                isf_raa_lanes b[3], z;
                for (int k = 0; k < 3; k++) {
                    canary(b[k], 0);
                    fill(b[k], in[k]);
                }
                canary(z, 0);
                isf_raa_perlin_n(n, &z, &b[0], &b[1], &b[2], seed);
                INFO("second order " << so << ", batch of " << n << ", isa " << isa);
                for (int i = 0; i < n; i++) {
                    isf_raa want, got;
                    isf_raa_perlin(&want, &in[0][size_t(i)], &in[1][size_t(i)], &in[2][size_t(i)], seed);
                    isf_raa_lane_get(&z, i, &got);
                    require_same_lane(i, want, got, in);
                }
                REQUIRE(canary_intact(z, n));
            }
        }
    }
    isf_noise_set_refinement(1);
}

void check_fractal_batches(int isa, bool lod = false) {
    Gen g(0xf8a + uint64_t(isa) + (lod ? 77 : 0));
    const int kinds[3] = {ISF_FRACTAL_FBM, ISF_FRACTAL_TURBULENCE, ISF_FRACTAL_RIDGED};
    for (int skip = 0; skip <= 2; skip++) {
        // skipping off, on, and on without the second-order form (whose octaves stop sooner)
        isf_noise_set_octave_skipping(skip > 0);
        isf_noise_set_refinement(skip < 2);
        for (int round = 0; round < 120; round++) {
            // (one round past the batch form's 64 octaves: the rule lane by lane)
            int kind = kinds[round % 3 == 2 ? g.pick(3) : 0], octaves = round == 7 ? 70 : 1 + g.pick(12), seed = g.pick(100);
            double lac = round % 4 == 3 ? 1.93 : 2.0, gain = round % 4 == 3 ? 0.61 : 0.5;
            for (int n : {1, 3, 5, 8, 9, 12, ISF_LANES}) { // (octave by octave, the octaves packed, both)
                std::vector<isf_raa> in[3], f;
                // one round in four, every coordinate plain (neutral; the batch's own path for fbm); else one in
                // ten of any kind
                bool plain = round % 4 == 1;
                // one round in four (of those not all plain), neighbouring cells, as a batch of the renderer's
                // holds them: one region moved by up to a few of its widths in each lane, so that lanes share
                // their lattice cell at the coarse octaves, in whole vectors or some of them (the batch's
                // shared corner gradients), and part where an octave's cells cross a lattice plane
                bool near = round % 4 == 2;
                isf_raa base[3] = {};
                if (near) // (drawn only here: the other rounds draw what they drew before these rounds came)
                    for (auto& c : base) c = region_coordinate(g, true);
                for (int i = 0; i < n; i++)
                    for (int k = 0; k < 3; k++) {
                        isf_raa c = base[k];
                        if (near) {
                            double r = std::fabs(c.u) + std::fabs(c.v) + std::fabs(c.t) + c.k;
                            isf_raa_make(&c, c.c + g.uni(-3, 3) * r, c.u, c.v, c.t, c.k);
                        }
                        in[k].push_back(near ? c : !plain && g.pick(10) == 0 ? g.value() : region_coordinate(g, plain));
                    }
                for (int i = 0; i < n; i++) f.push_back(footprint(g));
                isf_raa_lanes b[3], z, bf;
                for (int k = 0; k < 3; k++) {
                    canary(b[k], 0);
                    fill(b[k], in[k]);
                }
                canary(bf, 0);
                fill(bf, f);
                canary(z, 0);
                uint64_t e0, s0, e1, s1, e2, s2;
                isf_noise_counters(&e0, &s0);
                if (lod) isf_raa_fractal_lod_n(n, &z, &b[0], &b[1], &b[2], &bf, kind, octaves, lac, gain, seed);
                else isf_raa_fractal_n(n, &z, &b[0], &b[1], &b[2], kind, octaves, lac, gain, seed);
                isf_noise_counters(&e1, &s1);
                INFO("kind " << kind << ", " << octaves << " octaves, skipping " << skip << ", batch of " << n
                             << ", isa " << isa << (lod ? ", a level of detail" : ""));
                for (int i = 0; i < n; i++) {
                    isf_raa want, got;
                    if (lod) {
                        INFO("footprint " << text(f[size_t(i)]));
                        isf_raa_fractal_lod(&want, &in[0][size_t(i)], &in[1][size_t(i)], &in[2][size_t(i)], &f[size_t(i)],
                                            kind, octaves, lac, gain, seed);
                    } else {
                        isf_raa_fractal(&want, &in[0][size_t(i)], &in[1][size_t(i)], &in[2][size_t(i)], kind, octaves, lac,
                                        gain, seed);
                    }
                    isf_raa_lane_get(&z, i, &got);
                    require_same_lane(i, want, got, in);
                }
                isf_noise_counters(&e2, &s2);
                REQUIRE(e1 - e0 == e2 - e1); // the octaves evaluated and skipped, counted alike
                REQUIRE(s1 - s0 == s2 - s1);
                REQUIRE(canary_intact(z, n));
            }
        }
    }
    isf_noise_set_octave_skipping(1);
    isf_noise_set_refinement(1);
}

} // namespace

TEST_CASE("rAA batches: Perlin's noise, every lane the rule alone, both ISAs", "[property][raa][lanes][noise]") {
    REQUIRE(isf_raa_lanes_use(ISF_LANES_BASELINE) == ISF_LANES_BASELINE);
    check_perlin_batches(ISF_LANES_BASELINE);
    if (isf_raa_lanes_use(ISF_LANES_AVX2) == ISF_LANES_AVX2)
        check_perlin_batches(ISF_LANES_AVX2);
    else
        WARN("this CPU has no AVX2: only the baseline code is tested here");
}

TEST_CASE("rAA batches: fractal sums, every lane the rule alone, both ISAs", "[property][raa][lanes][noise]") {
    REQUIRE(isf_raa_lanes_use(ISF_LANES_BASELINE) == ISF_LANES_BASELINE);
    check_fractal_batches(ISF_LANES_BASELINE);
    if (isf_raa_lanes_use(ISF_LANES_AVX2) == ISF_LANES_AVX2)
        check_fractal_batches(ISF_LANES_AVX2);
    else
        WARN("this CPU has no AVX2: only the baseline code is tested here");
}

TEST_CASE("rAA batches: fractal sums under a level of detail, every lane the rule alone, both ISAs",
          "[property][raa][lanes][noise][lod]") {
    REQUIRE(isf_raa_lanes_use(ISF_LANES_BASELINE) == ISF_LANES_BASELINE);
    check_fractal_batches(ISF_LANES_BASELINE, true);
    if (isf_raa_lanes_use(ISF_LANES_AVX2) == ISF_LANES_AVX2)
        check_fractal_batches(ISF_LANES_AVX2, true);
    else
        WARN("this CPU has no AVX2: only the baseline code is tested here");
}

namespace {

// Pairs for min and max where hulls matter: operands with hulls (from square, sqrt, abs, max, exp) that
// are disjoint, that touch, whose hulls decide where their affine difference cannot, and that straddle;
// and the same value shifted a little (shared symbols: the difference decides).
void minmax_pair(Gen& g, isf_raa& x, isf_raa& y) {
    x = g.value();
    isf_raa c, t;
    switch (g.pick(4)) {
    case 0: y = g.value(); return;
    case 1: // x shifted by a constant: decided or straddling by a hair
        isf_raa_const(&c, g.pick(3) == 0 ? 0.0 : g.uni(-0.3, 0.3));
        isf_raa_add(&y, &x, &c);
        return;
    case 2: { // another hull-bearing value of the same symbols
        isf_raa a = g.affine(1, 0.5);
        isf_raa_square(&x, &a);
        isf_raa_const(&c, g.uni(-0.5, 0.5));
        isf_raa_add(&t, &a, &c);
        isf_raa_abs(&y, &t);
        return;
    }
    default: // a hull that is tighter than the affine range, against a constant near its ends
        isf_raa_sqrt(&t, &x);
        x = t;
        isf_raa_const(&y, g.uni(-0.5, 2.5));
        if (g.pick(2)) std::swap(x, y);
        return;
    }
}

bool neutral_value(const isf_raa& x) {
    // the hull says no more than the affine range (isf/raa.h): the infinite hull of a plain value
    return !(x.lo > -INFINITY) && !(x.hi < INFINITY);
}

} // namespace

TEST_CASE("rAA min and max: every batch lane, in place too, is the rule alone, hulls included",
          "[property][raa][lanes]") {
    Gen g(4242);
    int hull_decided = 0, hull_straddles = 0, diff_decided = 0;
    for (int isa : {ISF_LANES_BASELINE, ISF_LANES_AVX2}) {
        if (isf_raa_lanes_use(isa) != isa) {
            WARN("this CPU has no AVX2: only the baseline code is tested here");
            continue;
        }
        for (int round = 0; round < 4000; round++) {
            int is_max = round & 1;
            std::vector<isf_raa> in[3];
            std::vector<int> want_choice;
            std::vector<isf_raa> want;
            for (int i = 0; i < ISF_LANES; i++) {
                isf_raa x, y, w;
                minmax_pair(g, x, y);
                in[0].push_back(x);
                in[1].push_back(y);
                in[2].push_back(x);
                int c = is_max ? isf_raa_max_choice(&w, &x, &y) : isf_raa_min_choice(&w, &x, &y);
                want.push_back(w);
                want_choice.push_back(c);
                bool plain = neutral_value(x) && neutral_value(y);
                if (!plain && !isf_raa_is_top(&x) && !isf_raa_is_top(&y)) {
                    double lx, hx, ly, hy;
                    isf_raa_range(&x, &lx, &hx);
                    isf_raa_range(&y, &ly, &hy);
                    if (hx <= ly || hy <= lx) hull_decided++;
                    else if (c == ISF_CHOICE_BOTH && !same_raa(w, x) && !same_raa(w, y)) hull_straddles++;
                    else diff_decided++;
                }
                // the rule in place (z the same as x)
                isf_raa z;
                INFO((is_max ? "max" : "min") << " of " << text(x) << " and " << text(y));
                isf_raa xa = x;
                if (is_max)
                    isf_raa_max(&xa, &xa, &y);
                else
                    isf_raa_min(&xa, &xa, &y);
                REQUIRE(same_raa(xa, w));
                // the specialised form, undecided: the rule's decision
                uint8_t st = ISF_CHOICE_BOTH, dec = 7;
                int n = is_max ? isf_raa_max_spec(&z, &x, &y, &st, &dec) : isf_raa_min_spec(&z, &x, &y, &st, &dec);
                REQUIRE(same_raa(z, w));
                REQUIRE(n == (c != ISF_CHOICE_BOTH));
                REQUIRE(int(dec) == (c != ISF_CHOICE_BOTH ? c : 7));
            }
            int n = 1 + g.pick(ISF_LANES);
            isf_raa_lanes bx, by, z, zs;
            fill(bx, in[0]);
            fill(by, in[1]);
            canary(z, n);
            canary(zs, n);
            std::vector<uint8_t> st(ISF_LANES, ISF_CHOICE_BOTH), dec(ISF_LANES, 7);
            int count;
            if (is_max) {
                isf_raa_max_n(n, &z, &bx, &by);
                count = isf_raa_max_spec_n(n, &zs, &bx, &by, st.data(), dec.data());
            } else {
                isf_raa_min_n(n, &z, &bx, &by);
                count = isf_raa_min_spec_n(n, &zs, &bx, &by, st.data(), dec.data());
            }
            int want_count = 0;
            for (int i = 0; i < n; i++) {
                isf_raa got, gots;
                isf_raa_lane_get(&z, i, &got);
                isf_raa_lane_get(&zs, i, &gots);
                INFO("isa " << isa << ", lane " << i << " of " << n);
                require_same_lane(i, want[size_t(i)], got, in);
                require_same_lane(i, want[size_t(i)], gots, in);
                int c = want_choice[size_t(i)];
                REQUIRE(int(dec[size_t(i)]) == (c != ISF_CHOICE_BOTH ? c : 7));
                want_count += c != ISF_CHOICE_BOTH;
            }
            REQUIRE(count == want_count);
            REQUIRE(canary_intact(z, ISF_LANES_WRITTEN(n)));
            REQUIRE(canary_intact(zs, ISF_LANES_WRITTEN(n)));
        }
    }
    // every case of the rule with a hull was met
    INFO(hull_decided << " decided by the ranges, " << diff_decided << " by the difference, " << hull_straddles
                      << " straddling");
    CHECK(hull_decided > 1000);
    CHECK(diff_decided > 1000);
    CHECK(hull_straddles > 1000);
}

TEST_CASE("rAA min and max: the blend is no wider than (x + y)/2 -+ |x - y|/2 rule by rule", "[property][raa]") {
    // the rule the blend replaced, from the public rules; where x - y straddles zero both are affine
    // forms with the same coefficients up to rounding, and the blend's private radius is the smaller
    Gen g(99);
    int compared = 0;
    for (int round = 0; round < 200000; round++) {
        isf_raa x, y;
        minmax_pair(g, x, y);
        if (isf_raa_is_top(&x) || isf_raa_is_top(&y) || !isf_raa_affine_ok(&x) || !isf_raa_affine_ok(&y)) continue;
        isf_raa d, s, ad, r, old, blend;
        isf_raa_sub(&d, &x, &y);
        double a, b;
        isf_raa_range(&d, &a, &b);
        if (!(a < 0.0 && b > 0.0 && std::isfinite(a) && std::isfinite(b))) continue;
        for (int is_max = 0; is_max < 2; is_max++) {
            isf_raa_add(&s, &x, &y);
            isf_raa_abs(&ad, &d);
            if (is_max)
                isf_raa_add(&r, &s, &ad);
            else
                isf_raa_sub(&r, &s, &ad);
            isf_raa_scale(&old, &r, 0.5);
            int c = is_max ? isf_raa_max_choice(&blend, &x, &y) : isf_raa_min_choice(&blend, &x, &y);
            if (c != ISF_CHOICE_BOTH || !isf_raa_affine_ok(&old) || !isf_raa_affine_ok(&blend)) continue;
            double lx, hx, ly, hy;
            isf_raa_range(&x, &lx, &hx);
            isf_raa_range(&y, &ly, &hy);
            if (hx <= ly || hy <= lx) continue; // (decided by the ranges)
            INFO((is_max ? "max" : "min") << " of " << text(x) << " and " << text(y));
            INFO("rule by rule " << text(old) << ", the blend " << text(blend));
            double scale = std::fabs(x.c) + std::fabs(y.c) + std::fabs(x.u) + std::fabs(y.u) + std::fabs(x.v) +
                           std::fabs(y.v) + std::fabs(x.t) + std::fabs(y.t) + x.k + y.k;
            double tol = 1e-12 * scale + 1e-300;
            // the same slope's coefficients (the blend's slope may differ from abs's by rounding)
            CHECK(std::fabs(blend.u - old.u) <= tol + 1e-9 * std::fabs(old.u));
            CHECK(std::fabs(blend.v - old.v) <= tol + 1e-9 * std::fabs(old.v));
            CHECK(std::fabs(blend.t - old.t) <= tol + 1e-9 * std::fabs(old.t));
            CHECK(blend.k <= old.k * (1 + 1e-9) + tol);
            // and its range within the old one's, up to the same rounding
            double bl, bh, ol, oh;
            isf_raa_range(&blend, &bl, &bh);
            isf_raa_range(&old, &ol, &oh);
            CHECK(bl >= ol - tol - 1e-9 * std::fabs(ol));
            CHECK(bh <= oh + tol + 1e-9 * std::fabs(oh));
            compared++;
        }
    }
    INFO(compared << " straddling pairs compared");
    CHECK(compared > 20000);
}

TEST_CASE("rAA batches: a cell's coordinates, every lane isf_cell_coords alone, both ISAs", "[property][raa][lanes]") {
    std::mt19937_64 rng(2025);
    auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
    int tops = 0, checked = 0;
    for (int isa : {ISF_LANES_BASELINE, ISF_LANES_AVX2}) {
        if (isf_raa_lanes_use(isa) != isa) {
            WARN("this CPU has no AVX2: only the baseline code is tested here");
            continue;
        }
        for (int round = 0; round < 400; round++) {
            // a camera far out or near (a planet's scale to a millimetre's), and boxes of every size
            double s = std::pow(10.0, uni(-3, 7));
            isf_view v{{uni(-1, 1) * s, uni(-1, 1) * s, -4 * s}, {uni(-1, 1), uni(-1, 1), 0}, {0, 1, 0}, uni(5, 120), 800, 600};
            isf_camera cam;
            char err[128];
            REQUIRE(isf_camera_make(&v, &cam, err, sizeof err) == 0);
            int n = 1 + round % ISF_LANES;
            double box[6][ISF_LANES];
            for (int j = 0; j < n; j++) {
                double u = uni(-100, 900), du = std::pow(2.0, uni(-20, 10)), w = uni(-100, 700), dw = std::pow(2.0, uni(-20, 10));
                double t = std::pow(10.0, uni(-4, 4)) * s, dt = t * std::pow(2.0, uni(-30, 0));
                if (round % 7 == 3 && j == n / 2) t = 1e308, dt = 1e308; // (overflows: an affine top)
                box[0][j] = u, box[1][j] = u + du, box[2][j] = w, box[3][j] = w + dw, box[4][j] = t, box[5][j] = t + dt;
            }
            isf_raa_lanes xyz[3];
            isf_raa_cell_coords_n(n, &cam, box, xyz);
            for (int j = 0; j < n; j++) {
                isf_raa want[3], got;
                isf_cell_coords(&cam, box[0][j], box[1][j], box[2][j], box[3][j], box[4][j], box[5][j], want);
                for (int i = 0; i < 3; i++) {
                    isf_raa_lane_get(&xyz[i], j, &got);
                    INFO("isa " << isa << ", lane " << j << " of " << n << ", coordinate " << i << ": alone " << text(want[i])
                                << ", in the batch " << text(got));
                    REQUIRE(same_raa(want[i], got));
                    tops += std::isnan(got.c);
                    checked++;
                }
            }
        }
    }
    isf_raa_lanes_use(ISF_LANES_AVX2); // (back to the CPU's best)
    CHECK(checked > 3000);
    CHECK(tops > 0); // (the overflowing boxes were made top in both)
}
