// The C API (runtime/include/isf/isf.h): compiling (and its errors with line and column), params and
// scenes with their validation, renderers through the API giving the images of the renderer itself,
// image files, NULL and bad arguments everywhere, handle lifetimes, and the threading rules.
#include <catch2/catch.hpp>

#include "support.hpp"

#include "image_io.hpp"
#include "isf/isf.h"
#include "isf/render.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <sys/stat.h>
#include <thread>
#include <vector>

namespace {

const char* kParams = "param radius = 1.0;\nparam wobble = 0.08;\nlet r = radius + wobble * sin(5 * x);\n"
                      "surface = length(p) - r;\ncamera { eye = [0, 1.2, -3.8]; fov = 40; }\nimage { width = 64; height = 48; }\n";

struct Surface {
    isf_surface* s = nullptr;
    ~Surface() { isf_surface_destroy(s); }
};
struct Renderer {
    isf_renderer* r = nullptr;
    ~Renderer() { isf_renderer_destroy(r); }
};

// (options: NULL for the defaults; st, when given, gets the render's statistics)
std::vector<float> render_rgb(isf_surface* s, int w, int h, const isf_render_options* options = nullptr,
                              isf_stats* st = nullptr) {
    Renderer r;
    REQUIRE(isf_renderer_new(s, options, &r.r) == ISF_OK);
    int done = 0;
    while (!done) REQUIRE(isf_renderer_run(r.r, 0, 0, &done) == ISF_OK);
    std::vector<float> rgb(3 * size_t(w) * h);
    isf_image img{rgb.data(), nullptr, nullptr, nullptr, nullptr};
    REQUIRE(isf_renderer_read(r.r, &img) == ISF_OK);
    if (st) REQUIRE(isf_renderer_stats(r.r, st) == ISF_OK);
    return rgb;
}

std::string scratch_dir() {
    char tmpl[] = "/tmp/isf-api-XXXXXX";
    REQUIRE(mkdtemp(tmpl) != nullptr);
    return tmpl;
}

size_t entries(const std::string& dir) {
    size_t n = 0;
    if (DIR* d = opendir(dir.c_str())) {
        while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
        closedir(d);
    }
    return n;
}

} // namespace

TEST_CASE("api: version and status strings", "[unit][api]") {
    CHECK(std::string(isf_version()) == ISF_VERSION_STRING);
    CHECK(std::string(ISF_VERSION_STRING) ==
          std::to_string(ISF_VERSION_MAJOR) + "." + std::to_string(ISF_VERSION_MINOR) + "." + std::to_string(ISF_VERSION_PATCH));
    for (int s = 0; s <= 8; s++) CHECK(isf_status_string(isf_status(s)) != nullptr);
    CHECK(std::string(isf_status_string(ISF_OK)) == "ok");
    CHECK(std::string(isf_status_string(isf_status(99))) == "unknown status");
}

TEST_CASE("api: compile, params and the scene", "[unit][api]") {
    Surface s;
    REQUIRE(isf_surface_compile(kParams, "p.isf", &s.s) == ISF_OK);
    CHECK(std::string(isf_surface_error(s.s)) == "");
    CHECK(isf_surface_diagnostic_count(s.s) == 0);
    REQUIRE(isf_surface_param_count(s.s) == 2);
    CHECK(std::string(isf_surface_param_name(s.s, 0)) == "radius");
    CHECK(std::string(isf_surface_param_name(s.s, 1)) == "wobble");
    CHECK(isf_surface_param_name(s.s, 2) == nullptr);
    CHECK(isf_surface_param_name(s.s, -1) == nullptr);
    double v = 0;
    CHECK(isf_surface_get_param(s.s, "wobble", &v) == ISF_OK);
    CHECK(v == 0.08);
    CHECK(isf_surface_set_param(s.s, "radius", 0.5) == ISF_OK);
    CHECK(isf_surface_get_param(s.s, "radius", &v) == ISF_OK);
    CHECK(v == 0.5);
    CHECK(isf_surface_set_param(s.s, "nope", 1) == ISF_ERROR_NOT_FOUND);
    CHECK(std::string(isf_surface_error(s.s)) == "the surface has no param 'nope'");
    CHECK(isf_surface_set_param(s.s, "radius", NAN) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_param(s.s, "radius", INFINITY) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_get_param(s.s, "radius", &v) == ISF_OK);
    CHECK(v == 0.5); // unchanged

    isf_scene sc;
    REQUIRE(isf_surface_get_scene(s.s, &sc) == ISF_OK);
    CHECK(sc.eye[1] == 1.2);
    CHECK(sc.eye[2] == -3.8);
    CHECK(sc.width == 64);
    CHECK(sc.height == 48);
    CHECK(sc.ambient == 0.12); // a default
    CHECK(sc.bounds == ISF_BOUNDS_NONE);
    // invalid scenes are refused and change nothing
    auto refused = [&](isf_scene bad, const char* why) {
        CHECK(isf_surface_set_scene(s.s, &bad) == ISF_ERROR_ARGUMENT);
        CHECK(std::string(isf_surface_error(s.s)).find(why) != std::string::npos);
        isf_scene now;
        isf_surface_get_scene(s.s, &now);
        CHECK(std::memcmp(&now, &sc, sizeof now) == 0);
    };
    isf_scene bad = sc;
    bad.eye[0] = bad.target[0], bad.eye[1] = bad.target[1], bad.eye[2] = bad.target[2];
    refused(bad, "eye and target must differ");
    bad = sc, bad.fov_deg = 180;
    refused(bad, "field of view");
    bad = sc, bad.width = 0;
    refused(bad, "1 to 16384");
    bad = sc, bad.width = 16384, bad.height = 16384;
    refused(bad, "16384 x 16384 pixels is not supported");
    bad = sc, bad.up[0] = bad.up[1] = bad.up[2] = 0;
    refused(bad, "up");
    bad = sc, bad.albedo[1] = -1;
    refused(bad, "albedo");
    bad = sc, bad.light_direction[0] = NAN;
    refused(bad, "light's direction");
    bad = sc, bad.bounds = ISF_BOUNDS_BOX, bad.bounds_min[0] = 1, bad.bounds_max[0] = 1;
    refused(bad, "bounding box");
    bad = sc, bad.bounds = 7;
    refused(bad, "ISF_BOUNDS_NONE");
    // the parts
    const double eye[3] = {0, 0, -3}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    CHECK(isf_surface_set_camera(s.s, eye, target, up, 30) == ISF_OK);
    CHECK(isf_surface_set_camera(s.s, eye, eye, up, 30) == ISF_ERROR_ARGUMENT);
    const double dir[3] = {1, 1, -1}, col[3] = {1, 0.5, 0.5};
    CHECK(isf_surface_set_light(s.s, dir, col, 0.2) == ISF_OK);
    CHECK(isf_surface_set_image_size(s.s, 32, 24) == ISF_OK);
    CHECK(isf_surface_set_image_size(s.s, 32, -1) == ISF_ERROR_ARGUMENT);
    REQUIRE(isf_surface_get_scene(s.s, &sc) == ISF_OK);
    CHECK(sc.eye[2] == -3);
    CHECK(sc.fov_deg == 30);
    CHECK(sc.light_color[1] == 0.5);
    CHECK(sc.ambient == 0.2);
    CHECK(sc.width == 32);
    CHECK(sc.height == 24);
}

TEST_CASE("api: compile errors come with their line and column", "[unit][api]") {
    Surface s;
    CHECK(isf_surface_compile("let r = 1;\nsurface = length(p) - q;\n", "bad.isf", &s.s) == ISF_ERROR_COMPILE);
    REQUIRE(s.s != nullptr);
    std::string e = isf_surface_error(s.s);
    CHECK(e.find("bad.isf:2:23: error: unknown name 'q'") != std::string::npos);
    CHECK(e.find("surface = length(p) - q;\n                      ^") != std::string::npos);
    REQUIRE(isf_surface_diagnostic_count(s.s) == 1);
    int line = 0, col = 0;
    const char* msg = nullptr;
    CHECK(isf_surface_diagnostic(s.s, 0, &line, &col, &msg) == ISF_OK);
    CHECK(line == 2);
    CHECK(col == 23);
    CHECK(std::string(msg).find("unknown name 'q'") == 0);
    CHECK(isf_surface_diagnostic(s.s, 1, &line, &col, &msg) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_diagnostic(s.s, 0, nullptr, nullptr, nullptr) == ISF_OK);
    CHECK(isf_surface_param_count(s.s) == 0);
    // it renders nothing
    isf_renderer* r = reinterpret_cast<isf_renderer*>(1);
    CHECK(isf_renderer_new(s.s, nullptr, &r) == ISF_ERROR_STATE);
    CHECK(r == nullptr);
    CHECK(std::string(isf_surface_error(s.s)).find("did not compile") != std::string::npos);
    // several errors, one by one; a NUL byte in a file is an error, not the end of the text
    Surface m;
    CHECK(isf_surface_compile("surface = a + b;\n", nullptr, &m.s) == ISF_ERROR_COMPILE);
    CHECK(isf_surface_diagnostic_count(m.s) == 2);
    CHECK(std::string(isf_surface_error(m.s)).find("<source>:1:11: error") == 0);
    std::string dir = scratch_dir();
    std::string f = dir + "/nul.isf";
    std::ofstream(f, std::ios::binary) << std::string("surface = x;\0 junk\n", 19);
    Surface n;
    CHECK(isf_surface_compile_file(f.c_str(), &n.s) == ISF_ERROR_COMPILE);
    CHECK(std::string(isf_surface_error(n.s)).find("nul.isf:1:") != std::string::npos);
    // a missing file
    Surface io;
    CHECK(isf_surface_compile_file((dir + "/missing.isf").c_str(), &io.s) == ISF_ERROR_IO);
    CHECK(std::string(isf_surface_error(io.s)).find("cannot read") != std::string::npos);
    std::system(("rm -rf '" + dir + "'").c_str());
}

TEST_CASE("api: NULL and bad arguments are errors, never crashes", "[unit][api]") {
    isf_surface* s = nullptr;
    CHECK(isf_surface_compile(nullptr, "x", &s) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_compile("surface = x;", "x", nullptr) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_compile_file(nullptr, &s) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_from_aot(nullptr, &s) == ISF_ERROR_ARGUMENT);
    CHECK(s == nullptr);
    isf_surface_destroy(nullptr);
    isf_renderer_destroy(nullptr);
    isf_renderer_cancel(nullptr);
    CHECK(std::string(isf_surface_error(nullptr)) == "");
    CHECK(std::string(isf_renderer_error(nullptr)) == "");
    CHECK(isf_surface_param_count(nullptr) == 0);
    CHECK(isf_surface_param_name(nullptr, 0) == nullptr);
    CHECK(isf_surface_diagnostic_count(nullptr) == 0);
    double v;
    isf_scene sc;
    CHECK(isf_surface_get_param(nullptr, "r", &v) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_param(nullptr, "r", 1) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_get_scene(nullptr, &sc) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_scene(nullptr, &sc) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_image_size(nullptr, 1, 1) == ISF_ERROR_ARGUMENT);
    isf_renderer* r = nullptr;
    CHECK(isf_renderer_new(nullptr, nullptr, &r) == ISF_ERROR_ARGUMENT);
    CHECK(isf_renderer_run(nullptr, 1, 0, nullptr) == ISF_ERROR_ARGUMENT);
    isf_stats st;
    CHECK(isf_renderer_stats(nullptr, &st) == ISF_ERROR_ARGUMENT);
    isf_image img{};
    CHECK(isf_renderer_read(nullptr, &img) == ISF_ERROR_ARGUMENT);
    CHECK(isf_renderer_write_image(nullptr, "x.png", ISF_BUFFER_SHADE) == ISF_ERROR_ARGUMENT);

    Surface ok;
    REQUIRE(isf_surface_compile(kParams, "p.isf", &ok.s) == ISF_OK);
    CHECK(isf_surface_get_param(ok.s, nullptr, &v) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_get_param(ok.s, "radius", nullptr) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_param(ok.s, nullptr, 1) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_scene(ok.s, nullptr) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_get_scene(ok.s, nullptr) == ISF_ERROR_ARGUMENT);
    CHECK(isf_surface_set_camera(ok.s, nullptr, nullptr, nullptr, 40) == ISF_ERROR_ARGUMENT);
    CHECK(isf_renderer_new(ok.s, nullptr, nullptr) == ISF_ERROR_ARGUMENT);
    Renderer rr;
    REQUIRE(isf_renderer_new(ok.s, nullptr, &rr.r) == ISF_OK);
    CHECK(isf_renderer_stats(rr.r, nullptr) == ISF_ERROR_ARGUMENT);
    CHECK(isf_renderer_read(rr.r, nullptr) == ISF_ERROR_ARGUMENT);
    CHECK(isf_renderer_write_image(rr.r, nullptr, ISF_BUFFER_SHADE) == ISF_ERROR_ARGUMENT);
    CHECK(isf_renderer_write_image(rr.r, "/tmp/x.png", 17) == ISF_ERROR_ARGUMENT);
    CHECK(std::string(isf_renderer_error(rr.r)).find("no buffer 17") != std::string::npos);
    // options the renderer refuses: the message on the surface
    isf_render_options o;
    isf_render_options_default(&o);
    o.method = 9;
    isf_renderer* bad = nullptr;
    CHECK(isf_renderer_new(ok.s, &o, &bad) == ISF_ERROR_ARGUMENT);
    CHECK(bad == nullptr);
    CHECK(std::string(isf_surface_error(ok.s)).find("cannot render") == 0);
    // a descriptor from another version
    isf_aot_surface d{};
    d.abi = ISF_AOT_ABI + 1;
    CHECK(isf_surface_from_aot(&d, &s) == ISF_ERROR_UNSUPPORTED);
    CHECK(s == nullptr);
}

TEST_CASE("api: a render through the API is the renderer's own, with the params and scene set", "[unit][api]") {
    Surface s;
    REQUIRE(isf_surface_compile(kParams, "p.isf", &s.s) == ISF_OK);
    REQUIRE(isf_surface_set_param(s.s, "wobble", 0.2) == ISF_OK);
    const double eye[3] = {0.5, 1, -3.5}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    REQUIRE(isf_surface_set_camera(s.s, eye, target, up, 45) == ISF_OK);
    REQUIRE(isf_surface_set_image_size(s.s, 48, 40) == ISF_OK);
    std::vector<float> api = render_rgb(s.s, 48, 40);
    // the same by hand: the frontend, the JIT, isf_renderer_create
    auto fr = isf::test::compile_ok(kParams);
    isf::Kernels k = isf::test::kernels(fr->graph);
    std::vector<double> params{1.0, 0.2, 0};
    isf_view v{{0.5, 1, -3.5}, {0, 0, 0}, {0, 1, 0}, 45, 48, 40};
    isf_shading sh{{0.5, 0.7, -0.6}, {1, 1, 1}, {0.85, 0.8, 0.75}, {0, 0, 0}, 0.12, 0, 32};
    isf_bounds b{};
    isf_render_options o;
    isf_render_options_default(&o);
    isf_kernels kk{}; // (no pruning, batches nor level of detail)
    kk.point = k.point, kk.raa = k.raa, kk.params = params.data(), kk.nparams = 3, kk.value = k.value;
    kk.point_spec = k.point_spec, kk.raa_spec = k.raa_spec, kk.value_spec = k.value_spec;
    char err[256];
    isf_renderer* r = isf_renderer_create(&v, &sh, &b, &kk, &o, err, sizeof err);
    REQUIRE(r);
    while (!isf_renderer_step(r, 0, 0)) {
    }
    std::vector<float> direct(api.size());
    isf_image img{direct.data(), nullptr, nullptr, nullptr, nullptr};
    isf_renderer_snapshot(r, &img);
    isf_renderer_destroy(r);
    isf::test::jit().release(k.handle);
    long lit = 0;
    for (size_t i = 0; i < api.size(); i += 3) lit += api[i] > 0;
    CHECK(lit > 100);
    CHECK(api == direct);
    // a param change shows in a renderer made afterwards
    REQUIRE(isf_surface_set_param(s.s, "radius", 0.6) == ISF_OK);
    std::vector<float> smaller = render_rgb(s.s, 48, 40);
    long lit2 = 0;
    for (size_t i = 0; i < smaller.size(); i += 3) lit2 += smaller[i] > 0;
    CHECK(lit2 < lit);
    CHECK(lit2 > 0);
}

TEST_CASE("api: image files", "[unit][api]") {
    Surface s;
    REQUIRE(isf_surface_compile(kParams, "p.isf", &s.s) == ISF_OK);
    Renderer r;
    REQUIRE(isf_renderer_new(s.s, nullptr, &r.r) == ISF_OK);
    int done = 0;
    while (!done) REQUIRE(isf_renderer_run(r.r, 0, 0, &done) == ISF_OK);
    size_t n = 64 * 48;
    std::vector<float> rgb(3 * n), depth(n), normal(3 * n), variance(n), coverage(n);
    isf_image img{rgb.data(), depth.data(), normal.data(), variance.data(), coverage.data()};
    REQUIRE(isf_renderer_read(r.r, &img) == ISF_OK);
    std::string dir = scratch_dir();
    auto back = [&](const std::string& name, int& c) {
        int w, h;
        std::vector<float> px;
        REQUIRE(isf::read_image(dir + "/" + name, w, h, c, px) == "");
        CHECK(w == 64);
        CHECK(h == 48);
        return px;
    };
    int c;
    // PNG: 8 bits, as lround(255 v)
    REQUIRE(isf_renderer_write_image(r.r, (dir + "/shade.png").c_str(), ISF_BUFFER_SHADE) == ISF_OK);
    std::vector<float> png = back("shade.png", c);
    REQUIRE(c == 3);
    size_t off = 0;
    for (size_t i = 0; i < rgb.size(); i++) {
        float v = rgb[i] <= 0 ? 0 : rgb[i] >= 1 ? 1 : std::lround(255 * rgb[i]) / 255.0f;
        off += std::fabs(png[i] - v) > 1e-6f;
    }
    CHECK(off == 0);
    // PFM: the floats as they are (depth: +inf for the background)
    REQUIRE(isf_renderer_write_image(r.r, (dir + "/depth.pfm").c_str(), ISF_BUFFER_DEPTH) == ISF_OK);
    std::vector<float> pfm = back("depth.pfm", c);
    REQUIRE(c == 1);
    CHECK(std::memcmp(pfm.data(), depth.data(), n * sizeof(float)) == 0);
    REQUIRE(isf_renderer_write_image(r.r, (dir + "/normal.pfm").c_str(), ISF_BUFFER_NORMAL) == ISF_OK);
    CHECK(back("normal.pfm", c) == normal);
    // the 8-bit AOVs are scaled as isfc scales them (isf::aov_for_display, which calls the runtime's
    // scaling), then rounded as the PNG writer rounds
    REQUIRE(isf_renderer_write_image(r.r, (dir + "/variance.pgm").c_str(), ISF_BUFFER_VARIANCE) == ISF_OK);
    std::vector<float> pgm = back("variance.pgm", c);
    REQUIRE(c == 1);
    int ch;
    std::vector<float> want = isf::aov_for_display("variance", n, variance.data(), coverage.data(), ch);
    off = 0;
    for (size_t i = 0; i < n; i++) off += std::fabs(pgm[i] - std::lround(255 * want[i]) / 255.0f) > 1e-6f;
    CHECK(off == 0);
    REQUIRE(isf_renderer_write_image(r.r, (dir + "/normal.ppm").c_str(), ISF_BUFFER_NORMAL) == ISF_OK);
    CHECK(back("normal.ppm", c).size() == 3 * n);
    REQUIRE(isf_renderer_write_image(r.r, (dir + "/coverage.png").c_str(), ISF_BUFFER_COVERAGE) == ISF_OK);
    std::vector<float> cov = back("coverage.png", c);
    CHECK(c == 1);
    CHECK(cov == coverage);
    // failures leave no file
    size_t before = entries(dir);
    CHECK(isf_renderer_write_image(r.r, (dir + "/x.tif").c_str(), ISF_BUFFER_SHADE) == ISF_ERROR_UNSUPPORTED);
    CHECK(std::string(isf_renderer_error(r.r)).find(".png, .pfm, .ppm and .pgm") != std::string::npos);
    CHECK(isf_renderer_write_image(r.r, (dir + "/no/such/dir.png").c_str(), ISF_BUFFER_SHADE) == ISF_ERROR_IO);
    CHECK(std::string(isf_renderer_error(r.r)).find("cannot write") == 0);
    CHECK(isf_renderer_write_image(r.r, dir.c_str(), ISF_BUFFER_SHADE) == ISF_ERROR_UNSUPPORTED); // (a directory)
    CHECK(entries(dir) == before);
    std::system(("rm -rf '" + dir + "'").c_str());
}

TEST_CASE("api: lifetimes and threads", "[unit][api]") {
    // a renderer keeps its surface's kernels: the surface may go first
    isf_surface* s = nullptr;
    REQUIRE(isf_surface_compile(kParams, "p.isf", &s) == ISF_OK);
    isf_renderer* a = nullptr;
    isf_renderer* b = nullptr;
    REQUIRE(isf_renderer_new(s, nullptr, &a) == ISF_OK);
    REQUIRE(isf_renderer_new(s, nullptr, &b) == ISF_OK);
    isf_surface_destroy(s);
    // two renderers on two threads; a third thread reads snapshots and statistics meanwhile
    std::atomic<bool> stop{false};
    std::atomic<int> reads{0};
    std::thread reader([&] {
        std::vector<float> rgb(3 * 64 * 48);
        isf_image img{rgb.data(), nullptr, nullptr, nullptr, nullptr};
        isf_stats st;
        while (!stop.load()) {
            CHECK(isf_renderer_read(a, &img) == ISF_OK);
            CHECK(isf_renderer_stats(a, &st) == ISF_OK);
            reads++;
        }
    });
    std::thread other([&] {
        int done = 0;
        while (!done) isf_renderer_run(b, 0, 0, &done);
    });
    int done = 0;
    while (!done) REQUIRE(isf_renderer_run(a, 1000, 0, &done) == ISF_OK);
    other.join();
    stop = true;
    reader.join();
    CHECK(reads.load() > 0);
    isf_stats sa, sb;
    isf_renderer_stats(a, &sa);
    isf_renderer_stats(b, &sb);
    CHECK(sa.done == 1);
    CHECK(sa.iterations == sb.iterations);
    isf_renderer_destroy(b);
    // cancel from another thread: the run returns, not done, and later runs return at once
    isf_surface* big = nullptr;
    REQUIRE(isf_surface_compile("surface = length(p) - 1 - 0.1 * sin(20 * x) * sin(20 * y);\nimage { width = 800; height = 600; }\n",
                                "big.isf", &big) == ISF_OK);
    isf_renderer* c = nullptr;
    REQUIRE(isf_renderer_new(big, nullptr, &c) == ISF_OK);
    isf_surface_destroy(big);
    std::thread canceller([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        isf_renderer_cancel(c);
    });
    int cdone = 1;
    CHECK(isf_renderer_run(c, 0, 0, &cdone) == ISF_OK);
    canceller.join();
    CHECK(cdone == 0);
    isf_stats sc;
    isf_renderer_stats(c, &sc);
    CHECK(sc.cancelled == 1);
    CHECK(isf_renderer_run(c, 0, 0, &cdone) == ISF_OK);
    CHECK(cdone == 0);
    isf_renderer_destroy(c);
    isf_renderer_destroy(a);
}

TEST_CASE("api: a level of detail through the options, checked, with the file's params alone", "[unit][api][lod]") {
    const char* src = "param amp = 0.2;\nsurface = length(p) - 1 - amp * fbm(p * 3, 10, 2, 0.5);\n"
                      "camera { eye = [0, 0, -4]; fov = 40; }\nimage { width = 48; height = 36; }\n";
    Surface s;
    REQUIRE(isf_surface_compile(src, "lod.isf", &s.s) == ISF_OK);
    CHECK(isf_surface_param_count(s.s) == 1); // (the level of detail's inputs are not params)
    CHECK(isf_surface_param_name(s.s, 1) == nullptr);
    auto rgb_with = [&](double lod, isf_stats* st) {
        isf_render_options o;
        isf_render_options_default(&o);
        o.lod = lod;
        return render_rgb(s.s, 48, 36, &o, st);
    };
    isf_stats a, b;
    std::vector<float> exact = rgb_with(0, &a), off = render_rgb(s.s, 48, 36), cut = rgb_with(2, &b);
    CHECK(exact == off);
    CHECK(exact != cut);
    CHECK(a.lod == 0);
    CHECK(b.lod == 2);
    CHECK(b.raa_evals < a.raa_evals);
    for (double bad : {-1.0, double(NAN), double(INFINITY)}) {
        INFO(bad);
        isf_render_options o;
        isf_render_options_default(&o);
        o.lod = bad;
        Renderer r;
        CHECK(isf_renderer_new(s.s, &o, &r.r) == ISF_ERROR_ARGUMENT);
        CHECK(r.r == nullptr);
        CHECK(std::string(isf_surface_error(s.s)).find("invalid level of detail") != std::string::npos);
    }
}
