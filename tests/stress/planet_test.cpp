// Planet scale: a sphere of radius 6.4e6 with detail of size and amplitude 1e-2 (nine orders of
// magnitude), seen from 1e7 from its centre and from 10 above its surface (docs/robustness.md).
#include "stress_support.hpp"

using namespace isf;
using namespace isf::test;

namespace {

// The detail: a product of sines of period 2 pi / 100 (~6 cm), amplitude 1e-2; or Perlin noise of
// feature size 1e-2.
std::string planet(const std::string& detail, const std::string& camera) {
    return "let R = 6.4e6;\n"
           "surface = length(p) - R - " +
           detail + ";\n" + camera +
           "light { direction = [0.3, 1, -0.5]; }\n"
           "bounds sphere { center = [0, 0, 0]; radius = 6400001; }\n";
}
const std::string kSines = "0.01 * sin(100 * x) * sin(100 * y) * sin(100 * z)";
const std::string kNoise = "0.01 * perlin(p * 100)";
// from 1e7 from the centre: the planet fills 80 degrees of a 90 degree view
const std::string kFar = "camera { eye = [0, 0, -1e7]; target = [0, 0, 0]; fov = 90; }\n";
// 10 above the surface (at the north pole), looking 5.7 degrees down towards the horizon (11 km away)
const std::string kNear = "camera { eye = [0, 6400010, 0]; target = [1000, 6399910, 0]; fov = 40; }\n";
// 10 above the surface, looking straight down, 0.05 degrees: the pixels are about 1.5e-4 wide, the
// detail a hundred of them
const std::string kDown = "camera { eye = [0, 6400010, 0]; target = [0, 0, 0]; up = [0, 0, 1]; fov = 0.05; }\n";

} // namespace

TEST_CASE("Planet: from 1e7 - sine detail", "[stress][planet][fast]") {
    auto r = stress_case("planet far sines", planet(kSines, kFar), 64, 48);
    CHECK(r.prog.stats.leaves > 0);
    CHECK(r.d.ref > 1000); // the planet fills most of the view
}

TEST_CASE("Planet: 10 above the surface - towards the horizon - sine detail", "[stress][planet][fast]") {
    auto r = stress_case("planet near sines", planet(kSines, kNear), 64, 48);
    CHECK(r.prog.stats.leaves > 0);
    CHECK(r.d.ref > 500);
}

TEST_CASE("Planet: 10 above the surface - looking down at the detail", "[stress][planet][fast]") {
    auto r = stress_case("planet down sines", planet(kSines, kDown), 48, 48);
    CHECK(r.d.ref == 48 * 48);
}

TEST_CASE("Planet: noise detail - from 1e7 and from 10 above", "[stress][planet]") {
    auto a = stress_case("planet far noise", planet(kNoise, kFar), 96, 72);
    CHECK(a.d.ref > 2000);
    auto b = stress_case("planet near noise", planet(kNoise, kNear), 96, 72);
    CHECK(b.d.ref > 1000);
    auto c = stress_case("planet down noise", planet(kNoise, kDown), 64, 64);
    CHECK(c.d.ref == 64 * 64);
}
