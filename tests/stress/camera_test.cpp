// Degenerate cameras: up parallel (and antiparallel, and nearly parallel) to the view, the eye on the
// surface, the eye inside it; images of 1 x 1, 1 x 10000 and 10000 x 1 (docs/robustness.md).
#include "stress_support.hpp"

using namespace isf;
using namespace isf::test;

namespace {

std::string sphere_with(const std::string& camera, const std::string& image = "") {
    return "surface = length(p) - 1 + 0.05 * sin(7 * x) * sin(5 * y);\n" + camera + image +
           "bounds sphere { center = [0, 0, 0]; radius = 1.1; }\n";
}

} // namespace

TEST_CASE("Cameras: up parallel to the view", "[stress][camera][fast]") {
    struct C {
        const char* name;
        const char* camera;
    } cases[] = {
        {"up along the view", "camera { eye = [0, 4, 0]; target = [0, 0, 0]; up = [0, -1, 0]; }\n"},
        {"up against the view", "camera { eye = [0, 4, 0]; target = [0, 0, 0]; up = [0, 1, 0]; }\n"},
        {"up 1e-12 off the view", "camera { eye = [0, 4, 0]; target = [0, 0, 0]; up = [1e-12, 1, 0]; }\n"},
        {"up 1e-8 off the view", "camera { eye = [0, 4, 0]; target = [0, 0, 0]; up = [1e-8, 1, 0]; }\n"},
        {"up along a diagonal view", "camera { eye = [3, 3, 3]; target = [0, 0, 0]; up = [1, 1, 1]; }\n"},
    };
    for (const C& c : cases) {
        SECTION(c.name) {
            std::string src = sphere_with(c.camera);
            auto r = stress_case(c.name, src, 64, 48);
            CHECK(r.d.ref > 300);
            // the camera is orthonormal: pu, pv and the view direction at right angles, |pu| = |pv|
            const isf_camera& cam = r.prog.cam;
            auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
            double s = std::sqrt(dot(cam.pu, cam.pu));
            CHECK(std::fabs(dot(cam.pu, cam.pv)) <= 1e-12 * s * s);
            CHECK(std::fabs(dot(cam.pu, cam.forward)) <= 1e-12 * s);
            CHECK(std::fabs(dot(cam.pv, cam.forward)) <= 1e-12 * s);
            CHECK(std::fabs(std::sqrt(dot(cam.pv, cam.pv)) - s) <= 1e-12 * s);
        }
    }
}

TEST_CASE("Cameras: the eye on the surface and inside it", "[stress][camera][fast]") {
    struct C {
        const char* name;
        const char* src;
        long min_covered;
    } cases[] = {
        // on the unit sphere, looking in: the inside of the far wall fills the view
        {"eye on a sphere, looking in",
         "surface = length(p) - 1;\ncamera { eye = [0, 0, -1]; target = [0, 0, 0]; fov = 60; }\n"
         "bounds sphere { center = [0, 0, 0]; radius = 1.1; }\n",
         64 * 48},
        // on the sphere, looking along its tangent plane: the lower half of the view is inside it
        {"eye on a sphere, looking along it",
         "surface = length(p) - 1;\ncamera { eye = [0, 1, 0]; target = [0, 1, 1]; fov = 60; }\n"
         "bounds sphere { center = [0, 0, 0]; radius = 1.1; }\n",
         64 * 20},
        // on a bumpy sphere, without bounds (the depth planes derived from the target's distance)
        {"eye on a bumpy sphere, no bounds",
         "surface = length(p) - 1 + 0.05 * sin(7 * x) * sin(5 * y);\n"
         "camera { eye = [0, 0, -0.95]; target = [0, 0, 0]; fov = 60; }\n",
         64 * 40},
        // inside: the far wall, and a smaller sphere in front of it
        {"eye inside",
         "surface = max(length(p) - 1, 0.3 - length(p - [0, 0, 0.5]));\n"
         "camera { eye = [0, 0, -0.5]; target = [0, 0, 1]; fov = 90; }\n"
         "bounds sphere { center = [0, 0, 0]; radius = 1.1; }\n",
         64 * 48},
        // inside, at the centre: every ray meets the wall at distance 1
        {"eye at the centre", "surface = 1 - length(p);\ncamera { eye = [0, 0, 0]; target = [0, 0, 1]; fov = 120; }\n",
         64 * 48},
    };
    for (const C& c : cases) {
        SECTION(c.name) {
            auto r = stress_case(c.name, c.src, 64, 48);
            CHECK(r.d.ref >= c.min_covered);
        }
    }
}

TEST_CASE("Cameras: images of 1 x 1 and 1 x 10000", "[stress][camera][fast]") {
    std::string src = sphere_with("camera { eye = [0, 0, -4]; target = [0, 0, 0]; fov = 40; }\n");
    auto a = stress_case("1 x 1", src, 1, 1);
    CHECK(a.d.ref == 1);
    // off the sphere: nothing in the one pixel
    isf_view v{{3, 0, -4}, {3, 0, 0}, {0, 1, 0}, 10, 1, 1};
    CaseOptions o;
    o.view = &v;
    auto b = stress_case("1 x 1 empty", src, 1, 1, o);
    CHECK(b.d.ref == 0);
    auto c = stress_case("1 x 10000", src, 1, 10000);
    CHECK(c.d.ref > 2000);
}

TEST_CASE("Cameras: 10000 x 1 and 2 x 10000 at 170 degrees", "[stress][camera]") {
    std::string src = sphere_with("camera { eye = [0, 0, -4]; target = [0, 0, 0]; fov = 40; }\n");
    // the field of view is vertical: 0.02 degrees over one row make 10000 columns 120 degrees wide
    isf_view w{{0, 0, -4}, {0, 0, 0}, {0, 1, 0}, 0.02, 10000, 1};
    CaseOptions wo;
    wo.view = &w;
    auto a = stress_case("10000 x 1", src, 10000, 1, wo);
    CHECK(a.d.ref > 1000);
    isf_view v{{0, 0, -1.5}, {0, 0, 0}, {0, 1, 0}, 170, 2, 10000};
    CaseOptions o;
    o.view = &v;
    auto b = stress_case("2 x 10000 170 deg", src, 2, 10000, o);
    CHECK(b.d.ref > 1000);
}
