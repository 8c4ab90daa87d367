// cmake --install of this build tree into a temporary prefix (package/CMakeLists.txt): the installed
// files and the header on its own; libisf_runtime.so without LLVM or C++, libisf.so with the JIT, both
// exporting isf_ names only; the installed isfc, with its OpenImageIO module from the prefix; and
// examples/embed/ built against the prefix from outside, with CMake (find_package(isf)) and with
// pkg-config: its JIT program (render) and its ahead-of-time one (render_aot, libisf_runtime alone)
// draw the pixels that the installed isfc draws.
//
// Under the sanitizers the installed libraries are instrumented and need the sanitizers' runtime in
// the program: the example is then built with the project's compiler and -fsanitize=address,undefined.
// Every outside build runs in its own temporary directory; nothing is written into the source tree.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include "compiler/driver/image_io.hpp"

#include <cstdio>
#include <fcntl.h>
#include <set>
#include <sstream>
#include <sys/file.h>

namespace {

// What a shell command prints (stdout and stderr), and its exit status; under `timeout 600`.
std::string sh(const std::string& cmd, int* status) {
    std::string out;
    FILE* f = ::popen(("timeout 600 bash -c " + quote(cmd) + " 2>&1").c_str(), "r");
    if (!f) return out;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    int w = ::pclose(f);
    *status = w != -1 && WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    return out;
}

// The same, required to succeed.
std::string sh_ok(const std::string& cmd) {
    int status = -1;
    std::string out = sh(cmd, &status);
    INFO("$ " << cmd << "\n" << out);
    REQUIRE(status == 0);
    return out;
}

std::vector<std::string> words(const std::string& s) {
    std::vector<std::string> v;
    std::istringstream in(s);
    for (std::string w; in >> w;) v.push_back(w);
    return v;
}

// The build tree installed into a fresh prefix, once a process.  (Installs from one build tree take
// turns: each rewrites its install_manifest.txt.)
struct Prefix {
    std::string dir, libdir; // libdir: where libisf_runtime.so is (lib, or lib/<multiarch>)
};
const Prefix& installed() {
    static const Prefix p = [] {
        Prefix p;
        p.dir = fresh_dir("install-prefix");
        int lock = ::open((std::string(ISF_BINARY_DIR) + "/install_test.lock").c_str(), O_RDWR | O_CREAT, 0644);
        if (lock >= 0) ::flock(lock, LOCK_EX);
        int status = -1;
        std::string out = sh(quote(ISF_CMAKE_COMMAND) + " --install " + quote(ISF_BINARY_DIR) + " --prefix " + quote(p.dir), &status);
        if (lock >= 0) ::close(lock);
        INFO(out);
        REQUIRE(status == 0);
        std::string found = sh_ok("cd " + quote(p.dir) + " && find . -name libisf_runtime.so");
        REQUIRE(found.size() > 20);
        p.libdir = p.dir + "/" + found.substr(2, found.find("/libisf_runtime.so") - 2);
        return p;
    }();
    return p;
}

// An image, as 8-bit values (0..255) from what read_image gives.
struct Image {
    int w = 0, h = 0, channels = 0;
    std::vector<int> v;
};
Image image(const std::string& path) {
    Image im;
    std::vector<float> f;
    INFO(path);
    REQUIRE(isf::read_image(path, im.w, im.h, im.channels, f) == "");
    for (float x : f) im.v.push_back(int(x * 255.0f + 0.5f));
    return im;
}

// a and b are the same pixels (the same renderer and kernels, so exactly; the PNG files differ, as
// isfc writes them through OpenImageIO and the runtime with its own writer).
void check_same(const std::string& a, const std::string& b, int w, int h) {
    Image x = image(a), y = image(b);
    INFO(a << " against " << b);
    REQUIRE(x.w == w);
    REQUIRE(x.h == h);
    REQUIRE(y.w == w);
    REQUIRE(y.h == h);
    REQUIRE(x.channels == y.channels);
    long differ = 0;
    int most = 0;
    for (size_t i = 0; i < x.v.size(); i++)
        if (x.v[i] != y.v[i]) differ++, most = std::max(most, std::abs(x.v[i] - y.v[i]));
    INFO(differ << " of " << x.v.size() << " values differ, by at most " << most << "/255");
    CHECK(differ == 0);
    // not a blank image: the surface covers part of it
    long lit = 0;
    for (int v : x.v) lit += v > 20;
    CHECK(lit > long(x.v.size()) / 20);
}

// The C compiler for the example, its flags and its link flags: the project's compiler; under the
// sanitizers, with them, and, for clang, with the C++ parts of their runtime (the vptr check,
// operator new and delete) and libstdc++, which those need: libisf is C++ (a C program linked by
// clang's C driver gets neither).
std::string c_compiler() { return ISF_C_COMPILER; }
std::string c_flags() { return kSanitized ? "-fsanitize=address,undefined -fno-omit-frame-pointer" : ""; }
std::string link_flags() {
    if (!kSanitized) return "";
    if (!has(c_compiler(), "clang")) return "-fsanitize=address,undefined";
    return "-fsanitize=address,undefined -fsanitize-link-c++-runtime -lstdc++";
}

const std::string kEmbed = isf::test::source_path("examples/embed");

// The installed isfc's render of surface.isf (the reference), W x H, with these params.
std::string reference(const std::string& dir, int w, int h, const std::string& params = "") {
    std::string out = dir + "/ref.png";
    sh_ok(quote(installed().dir + "/bin/isfc") + " render " + quote(kEmbed + "/surface.isf") + " -o " + quote(out) +
          " --width " + std::to_string(w) + " --height " + std::to_string(h) + " -q" + params);
    return out;
}

} // namespace

TEST_CASE("install: isfc, the header, the libraries, the OpenImageIO module, the CMake package and pkg-config files",
          "[cli][install]") {
    const Prefix& p = installed();
    std::string lib = p.libdir;
    for (const std::string& f : {p.dir + "/bin/isfc", p.dir + "/include/isf/isf.h", lib + "/libisf_runtime.so",
                                 lib + "/libisf_runtime.so.0", lib + "/libisf_runtime.so.0.1.0", lib + "/libisf.so",
                                 lib + "/libisf.so.0", lib + "/libisf.so.0.1.0", p.dir + "/lib/isf/libisf_oiio.so",
                                 lib + "/cmake/isf/isfConfig.cmake", lib + "/cmake/isf/isfConfigVersion.cmake",
                                 lib + "/cmake/isf/isfTargets.cmake", lib + "/pkgconfig/isf.pc",
                                 lib + "/pkgconfig/isf-runtime.pc"}) {
        INFO(f);
        CHECK(exists(f));
    }
    // The public header alone: the others stay private, and it compiles on its own, in C and C++.
    CHECK(listing(p.dir + "/include/isf") == std::vector<std::string>{"isf.h"});
    std::string tu = write_file("install-header.c", "#include <isf/isf.h>\nint main(void) { return ISF_OK; }\n");
    sh_ok(quote(c_compiler()) + " -std=c11 -Wall -Wextra -pedantic -Werror -fsyntax-only -I" + quote(p.dir + "/include") +
          " " + quote(tu));
    sh_ok(quote(c_compiler()) + " -x c++ -std=c++17 -Wall -Wextra -pedantic -Werror -fsyntax-only -I" +
          quote(p.dir + "/include") + " " + quote(tu));

    // The installed isfc runs from the prefix and writes a TIFF through the module installed there (a
    // PNG needs no module: libpng writes it).
    std::string tif = fresh_dir("install-isfc") + "/sphere.tif";
    std::string out = sh_ok("LD_DEBUG=files " + quote(p.dir + "/bin/isfc") + " render " + quote(kSphere) + " -o " +
                            quote(tif) + " --width 64 --height 48 -q");
    bool from_prefix = false, from_build = false;
    std::istringstream lines(out);
    for (std::string l; std::getline(lines, l);) {
        if (!has(l, "libisf_oiio.so") || !has(l, "generating link map")) continue;
        from_prefix |= has(l, p.dir + "/bin/../lib/isf/libisf_oiio.so");
        from_build |= has(l, std::string(ISF_BINARY_DIR) + "/");
    }
    CHECK(from_prefix);
    CHECK_FALSE(from_build);
    Image im = image(tif);
    CHECK(im.w == 64);
    CHECK(im.h == 48);
}

TEST_CASE("install: libisf_runtime.so needs neither LLVM nor C++, and both libraries export isf_ names only",
          "[cli][install]") {
    const Prefix& p = installed();
    auto needed = [](const std::string& so) {
        std::set<std::string> n;
        std::istringstream in(sh_ok("readelf -d " + quote(so)));
        for (std::string l; std::getline(in, l);) {
            size_t a = l.find("(NEEDED)"), b = l.find('['), e = l.find(']');
            if (a != std::string::npos && b != std::string::npos && e > b) n.insert(l.substr(b + 1, e - b - 1));
        }
        return n;
    };
    auto exported = [](const std::string& so) {
        std::set<std::string> names;
        std::vector<std::string> w = words(sh_ok("nm -D --defined-only " + quote(so)));
        for (size_t i = 2; i < w.size(); i += 3) names.insert(w[i]);
        return names;
    };
    auto starts = [](const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; };

    std::set<std::string> runtime_needs = needed(p.libdir + "/libisf_runtime.so"), lib_needs = needed(p.libdir + "/libisf.so");
    std::string runtime_list, lib_list;
    for (const std::string& n : runtime_needs) runtime_list += " " + n;
    for (const std::string& n : lib_needs) lib_list += " " + n;
    INFO("libisf_runtime.so needs" << runtime_list << "; libisf.so needs" << lib_list);
    for (const std::string& n : runtime_needs) {
        CHECK_FALSE(has(n, "LLVM"));
        CHECK_FALSE(has(n, "stdc++"));
        CHECK_FALSE(has(n, "c++"));
    }
    bool llvm = false;
    for (const std::string& n : lib_needs) llvm |= has(n, "libLLVM");
    CHECK(llvm);

    std::set<std::string> runtime = exported(p.libdir + "/libisf_runtime.so"), lib = exported(p.libdir + "/libisf.so");
    INFO("libisf_runtime.so exports " << runtime.size() << " symbols, libisf.so " << lib.size());
    for (const std::set<std::string>* names : {&runtime, &lib})
        for (const std::string& s : *names) {
            INFO(s);
            CHECK_FALSE(starts(s, "_Z"));
            CHECK(starts(s, "isf_"));
        }
    for (const char* s : {"isf_renderer_new", "isf_surface_from_aot", "isf_renderer_write_image", "isf_raa_add",
                          "isf_perlin", "isf_version"}) {
        INFO(s);
        CHECK(runtime.count(s) == 1);
        CHECK(lib.count(s) == 1);
    }
    for (const char* s : {"isf_surface_compile", "isf_surface_compile_file"}) {
        INFO(s);
        CHECK(lib.count(s) == 1);
        CHECK(runtime.count(s) == 0);
    }
}

TEST_CASE("install: examples/embed as an outside CMake project: render (JIT) and render_aot draw what isfc draws",
          "[cli][install]") {
    const Prefix& p = installed();
    std::string d = fresh_dir("install-cmake"), b = d + "/build";
    sh_ok(quote(ISF_CMAKE_COMMAND) + " -S " + quote(kEmbed) + " -B " + quote(b) + " -G Ninja -DCMAKE_PREFIX_PATH=" +
          quote(p.dir) + " -DCMAKE_C_COMPILER=" + quote(c_compiler()) + " " + quote("-DCMAKE_C_FLAGS=" + c_flags()) + " " +
          quote("-DCMAKE_EXE_LINKER_FLAGS=" + link_flags()));
    sh_ok(quote(ISF_CMAKE_COMMAND) + " --build " + quote(b) + " -j 2");

    std::string ref = reference(d, 320, 240);
    std::string out = sh_ok("cd " + quote(d) + " && build/render " + quote(kEmbed + "/surface.isf") + " render.png");
    CHECK(has(out, "2 params"));
    CHECK(has(out, "bumps = 0.025"));
    CHECK(has(out, "done"));
    check_same(d + "/render.png", ref, 320, 240);
    out = sh_ok("cd " + quote(d) + " && build/render_aot render_aot.png");
    CHECK(has(out, "surface_example (compiled from "));
    check_same(d + "/render_aot.png", ref, 320, 240);

    // render_aot runs without LLVM: neither it nor what it loads needs libLLVM (or libisf).
    std::string ldd = sh_ok("ldd " + quote(b + "/render_aot"));
    INFO(ldd);
    CHECK(has(ldd, "libisf_runtime.so.0 => " + p.libdir));
    CHECK_FALSE(has(ldd, "LLVM"));
    CHECK_FALSE(has(ldd, "libisf.so"));
    CHECK(has(sh_ok("ldd " + quote(b + "/render")), "libLLVM"));
}

TEST_CASE("install: examples/embed with pkg-config: isf for render, isf-runtime for render_aot", "[cli][install]") {
    const Prefix& p = installed();
    std::string d = fresh_dir("install-pkg-config");
    std::string pc = "PKG_CONFIG_PATH=" + quote(p.libdir + "/pkgconfig") + " pkg-config ";
    CHECK(words(sh_ok(pc + "--modversion isf isf-runtime")) == std::vector<std::string>{"0.1.0", "0.1.0"});
    std::string cc = quote(c_compiler()) + " -std=c11 -Wall -Wextra -Werror " + c_flags() + " " + link_flags() + " ";
    std::string rpath = " -Wl,-rpath,\"$(" + pc + "--variable=libdir isf)\"";
    sh_ok("cd " + quote(d) + " && " + cc + quote(kEmbed + "/render.c") + " $(" + pc + "--cflags --libs isf)" + rpath +
          " -o render_pc");
    sh_ok(quote(p.dir + "/bin/isfc") + " compile " + quote(kEmbed + "/surface.isf") + " -o " + quote(d + "/surface.o") +
          " --name surface_example -q");
    sh_ok("cd " + quote(d) + " && " + cc + quote(kEmbed + "/render_aot.c") + " surface.o $(" + pc +
          "--cflags --libs isf-runtime)" + rpath + " -o render_aot_pc");

    // a param and the image size from the command line, as isfc render --param and --width/--height
    std::string ref = reference(d, 200, 150, " --param bumps=0");
    sh_ok("cd " + quote(d) + " && ./render_pc " + quote(kEmbed + "/surface.isf") + " render.png 200x150 bumps=0");
    check_same(d + "/render.png", ref, 200, 150);
    sh_ok("cd " + quote(d) + " && ./render_aot_pc render_aot.png 200x150 bumps=0");
    check_same(d + "/render_aot.png", ref, 200, 150);

    // what fails says why, with the status: an unknown param, a file with errors
    int status = -1;
    std::string out = sh("cd " + quote(d) + " && ./render_pc " + quote(kEmbed + "/surface.isf") + " x.png nope=1", &status);
    CHECK(status == 1);
    CHECK(has(out, "render: cannot set a param: not found"));
    std::string bad = write_file("install-bad.isf", "surface = length(p) - ;\n");
    out = sh("cd " + quote(d) + " && ./render_pc " + quote(bad) + " x.png", &status);
    CHECK(status == 1);
    CHECK(has(out, "install-bad.isf:1:23: error: "));
    CHECK(has(out, "render: cannot compile"));
    CHECK_FALSE(exists(d + "/x.png"));
}
