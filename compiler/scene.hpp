// Scene settings from an .isf file (camera, light, image, bounds), evaluated at compile time.
#pragma once
#include <array>

namespace isf {

using Vec3d = std::array<double, 3>;

struct Scene {
    // camera
    Vec3d eye{0, 0, -4}, target{0, 0, 0}, up{0, 1, 0};
    double fov_deg = 40;
    // light (direction points towards the light)
    Vec3d light_dir{0.5, 0.7, -0.6}, light_color{1, 1, 1}, albedo{0.85, 0.8, 0.75};
    double ambient = 0.12, specular = 0.0, shininess = 32;
    // image
    int width = 800, height = 600;
    Vec3d background{0.0, 0.0, 0.0};
    // bounds
    enum class Bounds { None, Sphere, Box } bounds = Bounds::None;
    Vec3d bounds_center{0, 0, 0};
    double bounds_radius = 0;
    Vec3d bounds_min{0, 0, 0}, bounds_max{0, 0, 0};
};

// Largest image side accepted (the renderer's buffers scale with width * height).
constexpr int kMaxImageSide = 16384;

} // namespace isf
