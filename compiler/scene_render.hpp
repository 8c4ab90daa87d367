// A compiled scene's settings as the renderer's structs (isf/render.h): what isfc render, the
// benchmarks and the tests hand to isf_renderer_create.
#pragma once
#include "scene.hpp"

#include "isf/render.h"

namespace isf {

// The camera; width and height 0 keep the scene's image size.
inline isf_view view_of(const Scene& sc, int width = 0, int height = 0) {
    isf_view v;
    for (int i = 0; i < 3; i++) v.eye[i] = sc.eye[i], v.target[i] = sc.target[i], v.up[i] = sc.up[i];
    v.fov_deg = sc.fov_deg;
    v.width = width ? width : sc.width;
    v.height = height ? height : sc.height;
    return v;
}

inline isf_shading shading_of(const Scene& sc) {
    isf_shading s;
    for (int i = 0; i < 3; i++)
        s.light_dir[i] = sc.light_dir[i], s.light_color[i] = sc.light_color[i], s.albedo[i] = sc.albedo[i],
        s.background[i] = sc.background[i];
    s.ambient = sc.ambient, s.specular = sc.specular, s.shininess = sc.shininess;
    return s;
}

inline isf_bounds bounds_of(const Scene& sc) {
    isf_bounds b{};
    b.kind = sc.bounds == Scene::Bounds::Sphere ? ISF_BOUNDS_SPHERE : sc.bounds == Scene::Bounds::Box ? ISF_BOUNDS_BOX : ISF_BOUNDS_NONE;
    for (int i = 0; i < 3; i++) b.center[i] = sc.bounds_center[i], b.min[i] = sc.bounds_min[i], b.max[i] = sc.bounds_max[i];
    b.radius = sc.bounds_radius;
    return b;
}

} // namespace isf
