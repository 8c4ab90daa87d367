// A compiled scene's settings as the renderer's structs (isf/render.h): what isfc render, the
// benchmarks and the tests hand to isf_renderer_create.
#pragma once
#include "jit.hpp"
#include "scene.hpp"

#include "isf/isf.h"
#include "isf/render.h"

#include <string>
#include <vector>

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

// The JIT's kernels as the renderer's struct, with params (one per param, then a 0); both must outlive
// the renderer's creation.
inline isf_kernels kernels_c(const Kernels& k, const std::vector<double>& params) {
    return isf_kernels{k.point,      k.raa,      params.data(), int(params.size()), k.value,
                       k.point_spec, k.raa_spec, k.value_spec,  k.prune_view(), k.raa_batch, k.raa_batch_spec,
                       k.lod,        k.nparams,    k.point_batch, k.value_batch,  k.point_batch_spec,
                       k.value_batch_spec};
}

inline isf_bounds bounds_of(const Scene& sc) {
    isf_bounds b{};
    b.kind = sc.bounds == Scene::Bounds::Sphere ? ISF_BOUNDS_SPHERE : sc.bounds == Scene::Bounds::Box ? ISF_BOUNDS_BOX : ISF_BOUNDS_NONE;
    for (int i = 0; i < 3; i++) b.center[i] = sc.bounds_center[i], b.min[i] = sc.bounds_min[i], b.max[i] = sc.bounds_max[i];
    b.radius = sc.bounds_radius;
    return b;
}


// The scene as the C API's struct (isf/isf.h); width and height 0 keep the scene's image size.
inline isf_scene scene_c(const Scene& sc, int width = 0, int height = 0) {
    isf_scene s{};
    for (int i = 0; i < 3; i++) {
        s.eye[i] = sc.eye[i], s.target[i] = sc.target[i], s.up[i] = sc.up[i];
        s.light_direction[i] = sc.light_dir[i], s.light_color[i] = sc.light_color[i], s.albedo[i] = sc.albedo[i];
        s.background[i] = sc.background[i];
        s.bounds_center[i] = sc.bounds_center[i], s.bounds_min[i] = sc.bounds_min[i], s.bounds_max[i] = sc.bounds_max[i];
    }
    s.fov_deg = sc.fov_deg;
    s.ambient = sc.ambient, s.specular = sc.specular, s.shininess = sc.shininess;
    s.width = width ? width : sc.width;
    s.height = height ? height : sc.height;
    s.bounds = sc.bounds == Scene::Bounds::Sphere ? ISF_BOUNDS_SPHERE : sc.bounds == Scene::Bounds::Box ? ISF_BOUNDS_BOX : ISF_BOUNDS_NONE;
    s.bounds_radius = sc.bounds_radius;
    return s;
}

// isfc renders through the C API (isf/isf.h), as an embedding program does: the JIT's kernels k of
// the graph g, the params' values (one per param of g, in order; more are ignored) and the scene go
// into a descriptor in memory, of the kind `isfc compile` writes into an object file, and
// isf_surface_from_aot makes the surface; the renderer is isf_renderer_new's.  The kernels' code must
// outlive the renderer (the caller keeps it).  Null with err on failure.
inline isf_renderer* api_renderer(const Kernels& k, const Graph& g, const std::vector<double>& values,
                                  const isf_scene& scene, const isf_render_options* ro, std::string& err) {
    std::vector<const char*> names;
    for (const ParamInfo& p : g.params) names.push_back(p.name.c_str());
    std::vector<double> v = values;
    v.resize(names.size() + 1, 0); // (the renderer adds the level of detail's)
    isf_aot_surface d{};
    d.abi = ISF_AOT_ABI;
    d.nparams = uint32_t(names.size());
    d.name = "isfc";
    d.source = "";
    d.point = reinterpret_cast<const void*>(k.point);
    d.raa = reinterpret_cast<const void*>(k.raa);
    d.value = reinterpret_cast<const void*>(k.value);
    d.raa_batch = reinterpret_cast<const void*>(k.raa_batch);
    d.point_batch = reinterpret_cast<const void*>(k.point_batch);
    d.value_batch = reinterpret_cast<const void*>(k.value_batch);
    d.param_names = names.data();
    d.param_defaults = v.data();
    d.scene = scene;
    d.lod = g.lod_params != 0;
    if (k.prune) {
        d.point_spec = reinterpret_cast<const void*>(k.point_spec);
        d.raa_spec = reinterpret_cast<const void*>(k.raa_spec);
        d.value_spec = reinterpret_cast<const void*>(k.value_spec);
        d.prune = k.prune_view();
        d.raa_batch_spec = reinterpret_cast<const void*>(k.raa_batch_spec);
        d.point_batch_spec = reinterpret_cast<const void*>(k.point_batch_spec);
        d.value_batch_spec = reinterpret_cast<const void*>(k.value_batch_spec);
    }
    isf_surface* s = nullptr;
    isf_status st = isf_surface_from_aot(&d, &s);
    if (st != ISF_OK) {
        err = std::string("the scene or the kernels were refused (") + isf_status_string(st) + ")";
        return nullptr;
    }
    isf_renderer* r = nullptr;
    if (isf_renderer_new(s, ro, &r) != ISF_OK) {
        err = isf_surface_error(s);
        if (err.rfind("cannot render: ", 0) == 0) err = err.substr(15);
    }
    isf_surface_destroy(s); // (the renderer holds its own reference)
    return r;
}

} // namespace isf
