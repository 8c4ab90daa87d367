// Functions at the edges of their domains: 1/x through zero, log and sqrt at 0, pow with negative bases
// and fractional exponents, huge exponents, exp overflow, catastrophic cancellation; fractal noise of
// 24 and 64 octaves; params at 1e300 and 1e-300 (docs/robustness.md).
#include "stress_support.hpp"

using namespace isf;
using namespace isf::test;

namespace {

// The default camera (from [0, 0, -4], 40 degrees) and a bounding sphere of radius 2.
std::string scene(const std::string& body) {
    return body + "\nbounds sphere { center = [0, 0, 0]; radius = 2; }\n";
}

struct Edge {
    const char* name;
    const char* source;
    long min_covered; // the reference covers at least this many of the 64 x 48 pixels
    bool staircase = false; // f is a staircase of rounding: the reference's tangent rule reports false hits
};

// Each has a surface to find, with the edge of a function's domain in view or inside it.
const Edge kEdges[] = {
    // the pole of 1/x on the plane x = 0 crosses the sphere: f jumps from -inf to +inf there
    {"reciprocal through zero", "surface = length(p) - 1 + 0.05 / x;", 600},
    {"reciprocal of a param through zero", "param a = 0;\nsurface = 1 / (length(p) - 1 + a);", 600},
    // log at 0 (and below: clamped to log(2^-1022)) on the plane x = 0, inside the solid
    {"log at zero", "surface = max(log(abs(x)), length(p) - 1.5);", 600},
    {"log of a shell", "surface = log(abs(length(p) - 1) + 1e-300) + 5;", 600},
    // sqrt at 0: 0 for negative arguments, infinite slope at 0
    {"sqrt at zero", "surface = sqrt(length(p) - 1) - 0.1;", 600},
    {"sqrt of a negative plane", "surface = max(sqrt(x) - 0.5, length(p) - 1.2);", 300},
    // negative bases with fractional exponents (taken as base 0), and integer exponents of negative bases
    {"pow: negative base, fractional exponent", "surface = pow(length(p) - 0.5, 1 / 3) - 0.5;", 300},
    {"pow: negative base, param exponent", "param e = 0.3333;\nsurface = pow(x, e) + pow(y, e) + pow(z, e) - 1.2;", 100},
    {"pow: negative base, integer param exponent",
     "param e = 3;\nsurface = pow(x, e) + pow(y, e) + pow(z, e) + 3 * dot(p, p) - 1;", 100},
    // huge exponents: 1e6 with C pow, 1001 by binary powering: +inf a little way off the surface
    {"pow: huge exponent", "surface = pow(length(p), 1e6) - 1;", 600},
    {"powi: huge odd exponent", "surface = (length(p) - 0.2) ^ 1001 - 0.5 ^ 1001;", 150},
    {"pow: huge negative exponent", "surface = 1 - pow(length(p), -1e4);", 600},
    // exp overflow (to +inf at 709.8)
    {"exp overflow", "surface = exp(1000 * (length(p) - 1)) - 1;", 600},
    {"exp overflow times zero", "surface = length(p) - 1 + 0 * exp(1e4 * x);", 600},
    {"exp underflow in a log", "surface = log(exp(-1000 * (length(p) - 0.5))) + 300;", 400},
    // catastrophic cancellation: x - x + tiny is exactly tiny; (x + 1e8) - 1e8 rounds x to 1.5e-8
    {"cancellation: x - x", "surface = x - x + length(p) - 1;", 600},
    {"cancellation: (x + 1e8) - 1e8 - x", "surface = length(p) - 1 + ((x + 1e8) - 1e8 - x) * 1e6;", 600},
    // f is a staircase of steps of 0.125 (the ulp of 1e15), 0 on the shell 0.9375 <= |p| <= 1.0625; the
    // ranges carry that rounding (+-0.22), so near the shell no segment is excluded and the
    // reference's tangent rule reports hits on rays that pass outside it, where f = 0.125
    {"cancellation: a difference of huge equal terms", "surface = (1e15 + length(p)) - (1e15 + 1);", 600, true},
};

} // namespace

TEST_CASE("Domain edges: every function at the edge of its domain", "[stress][domain][fast]") {
    for (const Edge& e : kEdges) {
        SECTION(e.name) {
            CaseOptions o;
            o.reference_false_hits = e.staircase;
            auto r = stress_case(e.name, scene(e.source), 64, 48, o);
            CHECK(r.d.ref >= e.min_covered);
        }
    }
}

TEST_CASE("Domain edges: x - x + tiny - a surface only rounding could show", "[stress][domain][fast]") {
    // f is exactly 1e-300 (> 0) everywhere: no surface.  The rAA range of x - x is the rounding of x
    // (its private symbols, 2^-1022 at least), which is never below 1e-300 in the view: every cell may
    // hold the surface.  Conservative (nothing real dropped), and bounded: each pixel's column goes
    // down to its first leaf, and the reference's tangent rule ends each ray.
    auto r = stress_case("x - x + 1e-300", scene("surface = x - x + 1e-300;"), 32, 24);
    CHECK(r.prog.stats.queue_dropped == 0);
}

TEST_CASE("Domain edges: noise of 24 octaves", "[stress][noise][fast]") {
    auto r = stress_case("fbm 24 octaves", scene("surface = length(p) - 1 - 0.3 * fbm(p * 2, 24, 2, 0.5);"), 48, 36);
    CHECK(r.d.ref > 300);
    CHECK(r.prog.stats.octaves_skipped > 0);
}

TEST_CASE("Domain edges: 64 octaves of each fractal sum - and lacunarity 3", "[stress][noise]") {
    auto a = stress_case("fbm 64 octaves", scene("surface = length(p) - 1 - 0.3 * fbm(p * 2, 64, 2, 0.5);"), 48, 36);
    CHECK(a.d.ref > 300);
    auto b = stress_case("ridged 64 octaves", scene("surface = length(p) - 1.2 + 0.3 * ridged(p, 64, 2, 0.5);"), 48, 36);
    CHECK(b.d.ref > 200);
    auto c = stress_case("turbulence 40 octaves, lacunarity 3",
                         scene("surface = length(p) - 1 + 0.3 * turbulence(p * 2, 40, 3, 0.6);"), 48, 36);
    CHECK(c.d.ref > 200);
}

TEST_CASE("Domain edges: params at 1e300 and 1e-300", "[stress][params][fast]") {
    struct P {
        const char* name;
        const char* src;
        long min_covered;
    } cases[] = {
        {"scaled by 1e300", "param big = 1e300;\nsurface = (length(p) - 1) * big;", 600},
        {"scaled by 1e300 twice (overflow)", "param big = 1e300;\nsurface = (length(p) - 1) * big * big;", 600},
        {"scaled by 1e-300", "param tiny = 1e-300;\nsurface = (length(p) - 1) * tiny;", 600},
        {"scaled by 1e-300 twice (underflow)", "param tiny = 1e-300;\nsurface = (length(p) - 1) * tiny * tiny;", 0},
        {"radius 1e300 over 1e300", "param big = 1e300;\nsurface = length(p) - big / big;", 600},
        {"a point scaled by 1e-300", "param tiny = 1e-300;\nsurface = length(p * tiny) / tiny - 1;", 0},
        {"noise of a point scaled by 1e300", "param big = 1e300;\nsurface = length(p) - 1 - 0.1 * perlin(p * big);", 600},
        {"noise of a point scaled by 1e-300", "param tiny = 1e-300;\nsurface = length(p) - 1 - perlin(p * tiny) / tiny;", 600},
    };
    for (const P& c : cases) {
        SECTION(c.name) {
            auto r = stress_case(c.name, scene(c.src), 64, 48);
            CHECK(r.d.ref >= c.min_covered);
        }
    }
}
