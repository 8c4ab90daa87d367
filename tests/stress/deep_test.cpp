// Deep subdivision: views where cells reach 60 and more k-d levels (isf_stats.max_level: the splits in
// u, v and t from the root cell), with fields of view of 0.01 and 170 degrees; the t-tree at its cap
// (ISF_MAX_T_LEVEL); cells as small as an ulp of their coordinates (docs/robustness.md).
#include "stress_support.hpp"

using namespace isf;
using namespace isf::test;

namespace {

// A ground plane h below the eye, seen from the origin looking along +z: the ray of a row at slope s
// below the horizon meets it at depth h / s, so the surface spans every depth from the steepest row's
// to the far plane (the rows at the horizon), and the pixel footprint with it.
std::string ground(const char* h, const char* fov, const char* target = "[0, 0, 1]") {
    return std::string("surface = y + ") + h + ";\ncamera { eye = [0, 0, 0]; target = " + target + "; fov = " + fov +
           "; }\nlight { direction = [0.2, 1, -0.3]; }\n";
}

} // namespace

TEST_CASE("Deep: 0.01 degrees - a plane 1e-9 below the eye - to 60 levels", "[stress][deep][fast]") {
    // no bounds: the depth planes are derived (1e-4 to 1e4 from the eye); the rows at slopes below
    // 1e-5 meet the plane behind the near plane, where a pixel is 1.4e-10 wide, the horizon rows at
    // the far plane.  Without the bound on a march's tests, marching behind the cells just above the
    // horizon (1e-9 from the plane) took 10^8 tests a cell.
    auto r = stress_case("deep 0.01 deg", ground("1e-9", "0.01"), 128, 128);
    CHECK(r.prog.stats.max_level >= 60);
    CHECK(r.prog.stats.marches_cut > 0); // the bound on a march is what ends it
    CHECK(r.d.ref > 128 * 5); // the rows that meet it between the depth planes
}

TEST_CASE("Deep: 170 degrees - a plane 1e-12 below the eye - depth planes 1e-16 to 1e4", "[stress][deep][fast]") {
    isf_render_options o;
    isf_render_options_default(&o);
    o.t_near = 1e-16, o.t_far = 1e4; // 20 orders of magnitude of depth; the t-tree reaches its cap
    CaseOptions c;
    c.options = &o;
    c.reference = false; // the reference derives its own planes: compared below with the same ones
    c.cells = 0;
    auto r = stress_case("deep 170 deg", ground("1e-12", "170"), 64, 48, c);
    CHECK(r.prog.stats.max_level >= 60);
    CHECK(r.prog.stats.max_t_level == ISF_MAX_T_LEVEL);
    // against the reference with the same planes
    o.method = ISF_METHOD_REFERENCE;
    SceneRenderer ref(ground("1e-12", "170"), 64, 48, ISF_METHOD_REFERENCE, &o);
    Rendered rr = finish_bounded(ref, 64 * 48);
    CHECK(buffer_problem(rr) == "");
    CoverDiff d = cover_diff(r.prog, rr);
    std::printf("[deep 170 deg] coverage: reference %ld, progressive %ld, dropped %ld, extra %ld\n", d.ref, d.test,
                d.dropped, d.extra);
    CHECK(d.dropped == 0);
    CHECK(d.ref > 64 * 20);
}

TEST_CASE("Deep: 0.01 degrees at 256 x 256 - and 170 degrees with derived planes", "[stress][deep]") {
    auto a = stress_case("deep 0.01 deg 256", ground("1e-9", "0.01"), 256, 256);
    CHECK(a.prog.stats.max_level >= 60);
    // 170 degrees with the derived planes (1e-17 to 1e-9 of a target 1e-13 away)
    auto b = stress_case("deep 170 deg derived", ground("1e-14", "170", "[0, 0, 1e-13]"), 64, 48);
    CHECK(b.d.ref > 64 * 15);
}

TEST_CASE("Deep: cells an ulp of their coordinates wide (1e-3 above a planet - 0.01 degrees)", "[stress][deep]") {
    // the pixels are 1.4e-9 wide at the surface, 1.5 ulps of a coordinate of 6.4e6
    std::string src = "surface = length(p) - 6.4e6;\n"
                      "camera { eye = [0, 6400000.001, 0]; target = [1, 6400000.0005, 0]; fov = 0.01; }\n"
                      "bounds sphere { center = [0, 0, 0]; radius = 6400001; }\n";
    auto r = stress_case("deep ulp cells", src, 64, 64);
    CHECK(r.d.ref > 0);
}
