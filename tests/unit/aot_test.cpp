// Ahead-of-time kernels: objects that the freshly built `isfc compile` made at build time
// (tests/CMakeLists.txt) are linked into this executable.  Each descriptor is read field by field (so
// that a layout that differs from isf.h's shows up as wrong values), compared with the front end's
// params and scene for the same file, and its three kernels are compared with the JIT's on random
// points and random rAA cells, for the JIT's two CPUs (the host's and the baseline, --cpu generic):
// every double the same, bit for bit, except that two NaNs are equal whatever their sign and payload
// (IEEE 754 leaves those to the instructions, and an AVX2 CPU's selection gives -nan where the
// baseline's gives nan).
#include "random_graph.hpp"
#include "support.hpp"

#include "isf/isf.h"
#include "isf/kernel.h"
#include "isf/spec.h"
#include "compiler/prune.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cfloat>
#include <cstddef>
#include <cmath>
#include <memory>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

extern "C" {
extern const isf_aot_surface isf_aot_params, isf_aot_params_host, isf_aot_cellular, isf_aot_csg, isf_aot_orbit,
    isf_aot_ops, isf_aot_big;
// the kernels are symbols of their own too
void isf_aot_params_point(const double p[3], const double* params, double out[4]);
void isf_aot_params_raa(const isf_raa xyz[3], const double* params, isf_raa* out);
double isf_aot_params_value(const double p[3], const double* params);
}

using namespace isf;
using namespace isf::test;

namespace {

struct Case {
    const isf_aot_surface* desc;
    const char* name;
    std::string path;
    bool host;
};

std::vector<Case> cases() {
    return {
        {&isf_aot_params, "params", source_path("examples/params.isf"), false},
        {&isf_aot_params_host, "params_host", source_path("examples/params.isf"), true},
        {&isf_aot_cellular, "cellular", source_path("examples/paper/fig8_cellular.isf"), false},
        {&isf_aot_csg, "csg", source_path("examples/csg.isf"), false},
        {&isf_aot_orbit, "orbit", source_path("examples/planet/orbit.isf"), true},
        {&isf_aot_ops, "ops", source_path("tests/unit/aot_ops.isf"), false},
        {&isf_aot_big, "big", std::string(ISF_AOT_DIR) + "/big.isf", false},
    };
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
// The same value: bit for bit (so +0 and -0 differ), NaN equal to NaN.
bool same(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return same_bits(a, b);
}
bool same(const isf_raa& a, const isf_raa& b) {
    return same(a.c, b.c) && same(a.u, b.u) && same(a.v, b.v) && same(a.t, b.t) && same(a.k, b.k);
}
std::string show(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%a (%.17g)", v, v);
    return buf;
}

void check_vec3(const double (&a)[3], const Vec3d& b) {
    for (int i = 0; i < 3; i++) CHECK(same_bits(a[i], b[i]));
}

// The region to sample: the bounds, or the cube of half-width 2 about the origin.
void region(const Scene& sc, Vec3d& lo, Vec3d& hi) {
    for (int i = 0; i < 3; i++) {
        if (sc.bounds == Scene::Bounds::Sphere)
            lo[i] = sc.bounds_center[i] - 1.1 * sc.bounds_radius, hi[i] = sc.bounds_center[i] + 1.1 * sc.bounds_radius;
        else if (sc.bounds == Scene::Bounds::Box)
            lo[i] = 1.1 * sc.bounds_min[i], hi[i] = 1.1 * sc.bounds_max[i];
        else
            lo[i] = -2, hi[i] = 2;
    }
}

} // namespace

TEST_CASE("aot: the descriptors hold the file's params and scene", "[unit][aot]") {
    for (const Case& c : cases()) {
        INFO(c.name << ": " << c.path);
        const isf_aot_surface& d = *c.desc;
        auto fr = compile_ok(read_text(c.path), c.path);
        const Graph& g = fr->graph;
        const Scene& sc = fr->scene;
        CHECK(d.abi == ISF_AOT_ABI);
        REQUIRE(d.nparams == g.params.size());
        REQUIRE(d.name != nullptr);
        CHECK(std::string(d.name) == c.name);
        REQUIRE(d.source != nullptr);
        CHECK(std::string(d.source) == c.path);
        CHECK(d.point != nullptr);
        CHECK(d.raa != nullptr);
        CHECK(d.value != nullptr);
        REQUIRE(d.param_names != nullptr);
        REQUIRE(d.param_defaults != nullptr);
        for (size_t i = 0; i < g.params.size(); i++) {
            REQUIRE(d.param_names[i] != nullptr);
            CHECK(std::string(d.param_names[i]) == g.params[i].name);
            CHECK(same_bits(d.param_defaults[i], g.params[i].value));
        }
        CHECK(d.param_names[d.nparams] == nullptr); // the names end with a NULL

        const isf_scene& s = d.scene;
        check_vec3(s.eye, sc.eye);
        check_vec3(s.target, sc.target);
        check_vec3(s.up, sc.up);
        CHECK(same_bits(s.fov_deg, sc.fov_deg));
        check_vec3(s.light_direction, sc.light_dir);
        check_vec3(s.light_color, sc.light_color);
        check_vec3(s.albedo, sc.albedo);
        CHECK(same_bits(s.ambient, sc.ambient));
        CHECK(same_bits(s.specular, sc.specular));
        CHECK(same_bits(s.shininess, sc.shininess));
        CHECK(s.width == sc.width);
        CHECK(s.height == sc.height);
        check_vec3(s.background, sc.background);
        int bounds = sc.bounds == Scene::Bounds::Sphere ? ISF_BOUNDS_SPHERE
                     : sc.bounds == Scene::Bounds::Box  ? ISF_BOUNDS_BOX
                                                        : ISF_BOUNDS_NONE;
        CHECK(s.bounds == bounds);
        check_vec3(s.bounds_center, sc.bounds_center);
        CHECK(same_bits(s.bounds_radius, sc.bounds_radius));
        check_vec3(s.bounds_min, sc.bounds_min);
        check_vec3(s.bounds_max, sc.bounds_max);
    }
    // what the files set, so that the comparisons above are not of defaults alone
    CHECK(isf_aot_params.nparams == 3);
    CHECK(std::string(isf_aot_params.param_names[2]) == "freq");
    CHECK(isf_aot_params.param_defaults[1] == 0.08);
    CHECK(isf_aot_params.scene.eye[1] == 1.2);
    CHECK(isf_aot_cellular.scene.bounds == ISF_BOUNDS_SPHERE);
    CHECK(isf_aot_cellular.scene.bounds_radius == 1.55);
    CHECK(isf_aot_csg.scene.bounds == ISF_BOUNDS_BOX);
    CHECK(isf_aot_csg.scene.bounds_min[0] == -1.2);
    CHECK(isf_aot_csg.scene.bounds_max[2] == 1.2);
    CHECK(isf_aot_csg.nparams == 0);
    CHECK(isf_aot_csg.scene.specular == 0.3);
    CHECK(isf_aot_orbit.scene.light_direction[0] == 0.6);
    CHECK(isf_aot_orbit.scene.albedo[2] == 0.42);
    // the planet's fbm takes a level of detail (its 4 params after the 2 of the file); the CSG has no octaves
    CHECK(isf_aot_orbit.lod == 1);
    CHECK(isf_aot_csg.lod == 0);
    // the layout isf.h declares, on this target (x86-64 and other LP64 targets)
    if (sizeof(void*) == 8) {
        CHECK(offsetof(isf_aot_surface, param_defaults) == 56);
        CHECK(offsetof(isf_aot_surface, scene) == 64);
        CHECK(offsetof(isf_scene, bounds_center) == 216);
        CHECK(sizeof(isf_scene) == 296);
        CHECK(offsetof(isf_aot_surface, point_spec) == 64 + 296);
        CHECK(offsetof(isf_aot_surface, raa_batch) == 64 + 296 + 32);
        CHECK(offsetof(isf_aot_surface, lod) == 64 + 296 + 48);
        CHECK(offsetof(isf_aot_surface, point_batch) == 64 + 296 + 56);
        CHECK(sizeof(isf_aot_surface) == 64 + 296 + 88);
    }
}

TEST_CASE("aot: the kernels are the descriptor's and have their own symbols", "[unit][aot]") {
    CHECK(isf_aot_params.raa_batch != nullptr); // (the batched rAA kernel; ABI 4)
    CHECK(isf_aot_params.point == reinterpret_cast<const void*>(&isf_aot_params_point));
    CHECK(isf_aot_params.raa == reinterpret_cast<const void*>(&isf_aot_params_raa));
    CHECK(isf_aot_params.value == reinterpret_cast<const void*>(&isf_aot_params_value));
    CHECK(isf_aot_params.point != isf_aot_params_host.point);
    // the batched point and value kernels (ABI 9): lane by lane the one-point kernels' doubles
    REQUIRE(isf_aot_params.point_batch != nullptr);
    REQUIRE(isf_aot_params.value_batch != nullptr);
    auto pb = reinterpret_cast<isf_point_batch_fn>(const_cast<void*>(isf_aot_params.point_batch));
    auto vb = reinterpret_cast<isf_value_batch_fn>(const_cast<void*>(isf_aot_params.value_batch));
    std::vector<double> params(isf_aot_params.param_defaults, isf_aot_params.param_defaults + isf_aot_params.nparams + 1);
    params.resize(params.size() + 8, 0.0); // (room for a level of detail's params)
    const double pts[ISF_POINT_LANES][3] = {{0.1, 0.2, 0.3}, {-0.7, 0.05, 0.9}, {2.5, -1.0, 0.0}, {0.0, 0.0, -0.4}};
    double soa[3 * ISF_POINT_LANES], vo[ISF_POINT_LANES], po[4 * ISF_POINT_LANES];
    for (int l = 0; l < ISF_POINT_LANES; l++)
        for (int k = 0; k < 3; k++) soa[k * ISF_POINT_LANES + l] = pts[l][k];
    vb(soa, params.data(), vo);
    pb(soa, params.data(), po);
    for (int l = 0; l < ISF_POINT_LANES; l++) {
        double o[4];
        isf_aot_params_point(pts[l], params.data(), o);
        CHECK(same(vo[l], isf_aot_params_value(pts[l], params.data())));
        for (int k = 0; k < 4; k++) CHECK(same(po[k * ISF_POINT_LANES + l], o[k]));
    }
}

// Which comparison needs which CPU: none needs the same one.  The AOT object and the JIT of the same
// CPU are the same IR through the same optimiser and backend (the same instructions); against the JIT
// of the other CPU the instructions differ (AVX encodings, other selections), but every operation of
// the kernels is IEEE-exact or a call of the same libm and the same natively compiled rules, and
// nothing is contracted or reassociated, so the values are the same: only NaNs' bits may differ.  Both
// pairs are checked, so that the suite passes on any x86-64 CPU and fails if code generation for one
// CPU starts to change a value.
TEST_CASE("aot: the kernels give the JIT's doubles on both CPUs", "[unit][aot]") {
    const double kInf = std::numeric_limits<double>::infinity();
    const double kSpecial[] = {0.0, -0.0, 1.0, -1.0, 1e-310, DBL_MIN, 1e300, -1e300, kInf, -kInf,
                               std::numeric_limits<double>::quiet_NaN()};
    for (const Case& c : cases())
        for (Jit::Cpu jit_cpu : both_cpus) {
            bool same_cpu = c.host == (jit_cpu == Jit::Cpu::Host);
            INFO(c.name << (c.host ? " (--cpu host)" : " (--cpu generic)") << " against the JIT's " << cpu_name(jit_cpu)
                        << (same_cpu ? " (the same instructions)" : " (other instructions)") << ": " << c.path);
            const isf_aot_surface& d = *c.desc;
            auto fr = compile_ok(read_text(c.path), c.path);
            if (std::string(c.name) == "big") CHECK(fr->graph.size() > 2000); // the non-optimising backend
            Kernels jk = kernels(fr->graph, jit_cpu);
            auto point = reinterpret_cast<isf_point_fn>(const_cast<void*>(d.point));
            auto value = reinterpret_cast<isf_value_fn>(const_cast<void*>(d.value));
            auto raa = reinterpret_cast<isf_raa_fn>(const_cast<void*>(d.raa));
            Vec3d lo, hi;
            region(fr->scene, lo, hi);
            double scale = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
            Rng rng(77);
            std::vector<double> params = default_params(fr->graph);
            long points = 0, cells = 0, mismatches = 0, nans = 0;
            for (int round = 0; round < 4000 && mismatches < 5; round++) {
                // the defaults, then now and then other values of the params
                if (round % 500 == 250)
                    for (size_t i = 0; i < d.nparams; i++) params[i] = d.param_defaults[i] * uniform(rng, 0.5, 1.5);
                if (round % 500 == 0)
                    for (size_t i = 0; i < d.nparams; i++) params[i] = d.param_defaults[i];
                double p[3];
                for (int i = 0; i < 3; i++) p[i] = uniform(rng, lo[i], hi[i]);
                if (round % 20 == 0) p[uniform_int(rng, 0, 2)] = kSpecial[uniform_int(rng, 0, int(std::size(kSpecial)) - 1)];
                double a[4], b[4];
                point(p, params.data(), a);
                jk.point(p, params.data(), b);
                double va = value(p, params.data()), vb = jk.value(p, params.data());
                points++;
                bool ok = same(va, vb);
                for (int i = 0; i < 4; i++) ok = ok && same(a[i], b[i]);
                nans += std::isnan(va);
                if (!ok) {
                    mismatches++;
                    FAIL_CHECK("point (" << show(p[0]) << ", " << show(p[1]) << ", " << show(p[2]) << "):\n aot  " << show(a[0])
                                         << " " << show(a[1]) << " " << show(a[2]) << " " << show(a[3]) << " value " << show(va)
                                         << "\n jit  " << show(b[0]) << " " << show(b[1]) << " " << show(b[2]) << " "
                                         << show(b[3]) << " value " << show(vb));
                }

                // a cell about the point, small (as in rendering) to the size of the region
                isf_raa cell[3];
                double radius = log_uniform(rng, 1e-9, 0.5) * scale;
                random_cell(rng, 1, radius, cell);
                for (int i = 0; i < 3; i++) cell[i].c = std::isfinite(p[i]) ? p[i] : uniform(rng, lo[i], hi[i]);
                isf_raa ra, rb;
                raa(cell, params.data(), &ra);
                jk.raa(cell, params.data(), &rb);
                cells++;
                if (!same(ra, rb)) {
                    mismatches++;
                    FAIL_CHECK("cell x " << show_raa(cell[0]) << "\n     y " << show_raa(cell[1]) << "\n     z "
                                         << show_raa(cell[2]) << "\n aot " << show_raa(ra) << "\n jit " << show_raa(rb));
                }
            }
            jit(jit_cpu).release(jk.handle);
            INFO(points << " points (" << nans << " NaN values), " << cells << " cells");
            CHECK(mismatches == 0);
            CHECK(points == 4000);
            CHECK(cells == 4000);
        }
}

TEST_CASE("aot: the specialised kernels and the choices are the JIT's", "[unit][aot][prune]") {
    int with_choices = 0;
    for (const Case& c : cases()) {
        INFO(c.name << ": " << c.path);
        const isf_aot_surface& d = *c.desc;
        auto fr = compile_ok(read_text(c.path), c.path);
        PruneTable t = prune_table(fr->graph);
        if (t.empty()) {
            CHECK(d.prune == nullptr);
            CHECK(d.raa_spec == nullptr);
            CHECK(d.point_spec == nullptr);
            CHECK(d.value_spec == nullptr);
            continue;
        }
        with_choices++;
        REQUIRE(d.prune != nullptr);
        REQUIRE(d.raa_spec != nullptr);
        REQUIRE(d.point_spec != nullptr);
        REQUIRE(d.value_spec != nullptr);
        const isf_prune_info& pi = *d.prune;
        REQUIRE(pi.nodes == fr->graph.size());
        CHECK(pi.output == t.output);
        REQUIRE(pi.nchoices == t.choices.size());
        CHECK(std::memcmp(pi.args, t.args.data(), t.args.size() * sizeof(uint32_t)) == 0);
        REQUIRE(pi.nsegments == t.seg_guard.size());
        CHECK(std::memcmp(pi.segment_guard, t.seg_guard.data(), t.seg_guard.size() * sizeof(uint32_t)) == 0);
        for (uint32_t j = 0; j < pi.nchoices; j++) {
            CHECK(pi.choices[j].node == t.choices[j].node);
            CHECK(pi.choices[j].left == t.choices[j].left);
            CHECK(pi.choices[j].right == t.choices[j].right);
        }
        auto point = reinterpret_cast<isf_point_spec_fn>(const_cast<void*>(d.point_spec));
        auto value = reinterpret_cast<isf_value_spec_fn>(const_cast<void*>(d.value_spec));
        auto raa = reinterpret_cast<isf_raa_spec_fn>(const_cast<void*>(d.raa_spec));
        Kernels jk = kernels(fr->graph, c.host ? Jit::Cpu::Host : Jit::Cpu::Generic);
        REQUIRE(jk.raa_spec);
        std::unique_ptr<isf_specs, void (*)(isf_specs*)> specs(isf_specs_create(&pi, 0), isf_specs_destroy);
        REQUIRE(specs);
        std::vector<uint8_t> da(pi.nchoices, ISF_CHOICE_BOTH), db(pi.nchoices, ISF_CHOICE_BOTH);
        std::vector<double> params = default_params(fr->graph);
        Vec3d lo, hi;
        region(fr->scene, lo, hi);
        double scale = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
        Rng rng(5);
        long decided = 0, mismatches = 0;
        for (int round = 0; round < 1000 && mismatches < 5; round++) {
            isf_raa cell[3];
            random_cell(rng, 1, log_uniform(rng, 1e-6, 0.2) * scale, cell);
            for (int i = 0; i < 3; i++) cell[i].c = uniform(rng, lo[i], hi[i]);
            isf_raa ra, rb;
            const isf_spec* root = isf_specs_get(specs.get(), 0);
            int na = raa(cell, params.data(), root, da.data(), &ra);
            int nb = jk.raa_spec(cell, params.data(), root, db.data(), &rb);
            bool ok = na == nb && same(ra, rb) && da == db;
            uint32_t id = na ? isf_specs_refine(specs.get(), 0, da.data()) : 0;
            std::fill(db.begin(), db.end(), ISF_CHOICE_BOTH);
            decided += na > 0;
            const isf_spec* sp = isf_specs_get(specs.get(), id);
            double e[6] = {uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1), 0, 0, 0};
            double p[3], a[4], b[4];
            sample_point(cell, e, p);
            point(p, params.data(), sp, a);
            jk.point_spec(p, params.data(), sp, b);
            for (int i = 0; i < 4; i++) ok = ok && same(a[i], b[i]);
            ok = ok && same(value(p, params.data(), sp), jk.value_spec(p, params.data(), sp));
            if (!ok) {
                mismatches++;
                FAIL_CHECK("cell x " << show_raa(cell[0]) << "\n     y " << show_raa(cell[1]) << "\n     z " << show_raa(cell[2])
                                     << "\n aot " << show_raa(ra) << " (" << na << " decided)\n jit " << show_raa(rb) << " ("
                                     << nb << " decided)");
            }
        }
        jit(c.host ? Jit::Cpu::Host : Jit::Cpu::Generic).release(jk.handle);
        CHECK(mismatches == 0);
        CHECK(decided > 0);
    }
    CHECK(with_choices >= 2);
}

TEST_CASE("aot: NaN compares as a value, whatever its bits", "[unit][aot]") {
    // the comparison above: a NaN of either sign equals a NaN, and nothing else; zeros keep their sign
    double qnan = std::numeric_limits<double>::quiet_NaN(), neg = -qnan;
    CHECK(!same_bits(qnan, neg));
    CHECK(same(qnan, neg));
    CHECK(!same(qnan, 0.0));
    CHECK(!same(1.0, qnan));
    CHECK(!same(0.0, -0.0));
    CHECK(same(-0.0, -0.0));
}
