// isfc compile FILE.isf -o OUT.o: wrong command lines (status 2), files with errors and outputs that
// cannot be written (status 1, nothing written), and the object itself: its symbols (the descriptor and
// three kernels defined; nothing undefined but the runtime's rules and noise, libm and the compiler's
// memcpy/memset), an ELF relocatable, position-independent file; and a C program that links it with
// libisf_runtime alone and prints what `isfc eval` prints.  (tests/unit/aot_test.cpp compares the
// kernels with the JIT's bit for bit.)
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include <cstdio>
#include <map>
#include <set>
#include <sstream>

namespace {

// The stdout of a shell command, and its exit status.
std::string sh(const std::string& cmd, int* status = nullptr) {
    std::string out;
    FILE* f = ::popen(("bash -c " + quote(cmd) + " 2>&1").c_str(), "r");
    if (!f) return out;
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    int w = ::pclose(f);
    if (status) *status = w != -1 && WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    return out;
}

std::vector<std::string> lines(const std::string& s) {
    std::vector<std::string> v;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);)
        if (!l.empty()) v.push_back(l);
    return v;
}

// `nm` of an object: defined global symbols (name -> type letter), and undefined ones.
struct Symbols {
    std::map<std::string, char> defined;
    std::set<std::string> undefined;
};
Symbols symbols(const std::string& obj) {
    Symbols s;
    int status = -1;
    for (const std::string& l : lines(sh("nm -g " + quote(obj), &status))) {
        std::istringstream in(l);
        std::vector<std::string> f;
        for (std::string w; in >> w;) f.push_back(w);
        if (f.size() == 2 && f[0] == "U") s.undefined.insert(f[1]);
        else if (f.size() == 3) s.defined[f[2]] = f[1][0];
    }
    REQUIRE(status == 0);
    return s;
}

// What an object may leave undefined: the runtime's rAA rules and noise, libm, and what the compiler
// calls for itself.
bool allowed_undefined(const std::string& name) {
    static const std::set<std::string> kLibm = {"sin", "cos", "exp", "log", "pow", "floor", "sqrt", "fabs", "fmin", "fmax"};
    static const std::set<std::string> kOther = {"isf_perlin", "isf_sparse", "isf_worley", "isf_fractal", "isf_fractal_lod", "isf_lod_depth", "memcpy", "memset"};
    return name.rfind("isf_raa_", 0) == 0 || kLibm.count(name) || kOther.count(name);
}

void check_object(const std::string& obj, const std::string& name) {
    INFO(obj);
    REQUIRE(exists(obj));
    Symbols s = symbols(obj);
    std::map<std::string, char> want = {{"isf_aot_" + name, 'D'},
                                        {"isf_aot_" + name + "_point", 'T'},
                                        {"isf_aot_" + name + "_raa", 'T'},
                                        {"isf_aot_" + name + "_value", 'T'},
                                        {"isf_aot_" + name + "_raa_batch", 'T'},
                                        {"isf_aot_" + name + "_point_batch", 'T'},
                                        {"isf_aot_" + name + "_value_batch", 'T'}};
    REQUIRE(s.defined.size() == 7);
    for (auto& [sym, type] : want) {
        INFO(sym);
        REQUIRE(s.defined.count(sym));
        // the descriptor is a constant with relocations: .data.rel.ro (D), or .rodata (R)
        if (type == 'D') CHECK((s.defined[sym] == 'D' || s.defined[sym] == 'R'));
        else CHECK(s.defined[sym] == 'T');
    }
    for (const std::string& u : s.undefined) {
        INFO("undefined: " << u);
        CHECK(allowed_undefined(u));
    }
    std::string header = sh("readelf -h " + quote(obj));
    CHECK(has(header, "REL (Relocatable file)"));
#if defined(__x86_64__)
    // position-independent: no absolute 32-bit relocations (those a PIE or shared library rejects)
    std::string relocs = sh("readelf -rW " + quote(obj));
    CHECK(has(relocs, "R_X86_64_PLT32")); // (it has relocations at all)
    CHECK_FALSE(has(relocs, "R_X86_64_32 "));
    CHECK_FALSE(has(relocs, "R_X86_64_32S "));
#endif
    // a non-executable stack, as a C compiler's objects have
    CHECK(has(sh("readelf -SW " + quote(obj)), ".note.GNU-stack"));
}

} // namespace

TEST_CASE("isfc compile: wrong command lines exit with 2 and write nothing", "[cli][compile]") {
    std::string d = fresh_dir("compile-usage");
    std::string o = d + "/s.o";
    check_usage_error(isfc({"compile"}), "'compile' needs a FILE.isf");
    check_usage_error(isfc({"compile", kSphere, kSphere, "-o", o}), "'compile' takes one FILE.isf");
    check_usage_error(isfc({"compile", kSphere}), "'compile' needs -o FILE.o");
    for (const char* bad : {"s.png", "s", "s.obj", "s.o.txt", ".o", "sub/.o"})
        check_usage_error(isfc({"compile", kSphere, "-o", d + "/" + bad}), "-o needs a name ending in .o");
    check_usage_error(isfc({"compile", kSphere, "-o"}), "option '-o' needs an output path");
    for (const char* bad : {"1ball", "my-ball", "", "ball.o", "b all", "\xc3\xa9t\xc3\xa9"})
        check_usage_error(isfc({"compile", kSphere, "-o", o, "--name", bad}), "'--name' needs a C identifier");
    check_usage_error(isfc({"compile", kSphere, "-o", o, "--name"}), "option '--name' needs a C identifier");
    check_usage_error(isfc({"compile", kSphere, "-o", o, "--cpu", "native"}), "'--cpu' is generic");
    check_usage_error(isfc({"compile", kSphere, "-o", o, "--cpu", ""}), "'--cpu' is generic");
    check_usage_error(isfc({"compile", kSphere, "-o", o, "--cpu"}), "option '--cpu' needs generic or host");
    check_usage_error(isfc({"compile", kSphere, "-o", o, "--radius", "1"}), "'compile' does not take the option '--radius'");
    check_usage_error(isfc({"compile", kSphere, "-o", o, "--param", "r=1"}), "'compile' does not take the option '--param'");
    // options of compile are not other commands'
    check_usage_error(isfc({"check", kSphere, "--name", "x"}), "'check' does not take the option '--name'");
    check_usage_error(isfc({"render", kSphere, "-o", d + "/x.png", "--cpu", "host"}), "'render' does not take the option '--cpu'");
    CHECK(listing(d).empty());
    Run h = isfc({"--help"});
    CHECK(has(h.out, "  compile FILE.isf -o OUT.o [--name NAME] [--cpu generic|host]"));
}

TEST_CASE("isfc compile: bad outputs and files with errors exit with 1 and write nothing", "[cli][compile]") {
    std::string d = fresh_dir("compile-bad");
    auto fails = [&](std::initializer_list<std::string> args, const std::string& message) {
        Run r = isfc(args);
        INFO(r.err);
        CHECK(r.status == 1);
        CHECK(r.out.empty());
        CHECK(r.err.rfind("isfc: error: ", 0) == 0);
        CHECK(has(r.err, message));
    };
    fails({"compile", kSphere, "-o", d + "/missing/s.o"}, "does not exist");
    std::system(("mkdir " + quote(d + "/dir.o") + " && touch " + quote(d + "/file")).c_str());
    fails({"compile", kSphere, "-o", d + "/dir.o"}, "is a directory");
    fails({"compile", kSphere, "-o", d + "/file/s.o"}, "is not a directory");
    fails({"compile", d + "/no-such.isf", "-o", d + "/s.o"}, "cannot read");
    if (::geteuid() != 0) { // (root writes anywhere)
        std::string ro = d + "/read-only";
        std::system(("mkdir " + quote(ro) + " && chmod 555 " + quote(ro)).c_str());
        fails({"compile", kSphere, "-o", ro + "/s.o"}, "is not writable");
        CHECK(listing(ro).empty());
        std::system(("chmod 755 " + quote(ro) + " && rmdir " + quote(ro)).c_str());
    }
    // the output is the input: refused, the input unchanged
    std::string src = d + "/scene.o";
    std::system(("cp " + quote(kSphere) + " " + quote(src)).c_str());
    fails({"compile", src, "-o", src}, "is the input file");
    CHECK(isf::test::read_text(src) == isf::test::read_text(kSphere));
    CHECK(listing(d) == (std::vector<std::string>{"dir.o", "file", "scene.o"}));

    // errors in the file: the diagnostics, status 1, no object (and an old one is left as it was)
    std::string bad = write_file("compile-bad.isf", "let radius = 1;\nsurface = length(p) - radus;\n");
    std::string out = d + "/bad.o";
    Run e = isfc({"compile", bad, "-o", out});
    CHECK(e.status == 1);
    CHECK(e.out.empty());
    CHECK(e.err.rfind(bad + ":2:23: error: unknown name 'radus'; did you mean 'radius'?\n", 0) == 0);
    CHECK_FALSE(exists(out));
    std::ofstream(out) << "old";
    Run e2 = isfc({"compile", bad, "-o", out});
    CHECK(e2.status == 1);
    CHECK(isf::test::read_text(out) == "old");
    CHECK(listing(d) == (std::vector<std::string>{"bad.o", "dir.o", "file", "scene.o"})); // no temporary file left
    // the compile limits apply
    Run big = isfc({"compile", kSphere, "-o", d + "/limit.o", "--max-nodes", "3"});
    CHECK(big.status == 1);
    CHECK(has(big.err, "error:"));
    CHECK_FALSE(exists(d + "/limit.o"));
}

TEST_CASE("isfc compile writes the kernels and the descriptor as a PIC object", "[cli][compile]") {
    std::string d = fresh_dir("compile-ok");
    // the default name: the file's base name
    std::string params = isf::test::source_path("examples/params.isf");
    Run r = isfc({"compile", params, "-o", d + "/params.o"});
    INFO(r.err);
    REQUIRE(r.status == 0);
    CHECK(r.out.empty());
    CHECK(r.err == "isfc: wrote " + d + "/params.o (params: 3 params; declare it as: extern const isf_aot_surface isf_aot_params;)\n");
    check_object(d + "/params.o", "params");

    // --name, --cpu host, -q; noise (cellular), a surface without params
    std::string cellular = isf::test::source_path("examples/paper/fig8_cellular.isf");
    Run q = isfc({"compile", cellular, "-o", d + "/cell.o", "--name", "Cell_2", "--cpu", "host", "-q"});
    INFO(q.err);
    REQUIRE(q.status == 0);
    CHECK(q.out.empty());
    CHECK(q.err.empty());
    check_object(d + "/cell.o", "Cell_2");
    CHECK(symbols(d + "/cell.o").undefined.count("isf_worley"));
    Run g = isfc({"compile", cellular, "-o", d + "/cell-generic.o", "--cpu", "generic", "--quiet"});
    REQUIRE(g.status == 0);
    check_object(d + "/cell-generic.o", "fig8_cellular");
    Run s = isfc({"compile", kSphere, "-o", d + "/sphere.o"});
    REQUIRE(s.status == 0);
    CHECK(has(s.err, "(sphere: 0 params;"));
    check_object(d + "/sphere.o", "sphere");
    std::string orbit = isf::test::source_path("examples/planet/orbit.isf");
    REQUIRE(isfc({"compile", orbit, "-o", d + "/orbit.o"}).status == 0);
    check_object(d + "/orbit.o", "orbit");
    CHECK(symbols(d + "/orbit.o").undefined.count("isf_fractal_lod")); // (its fbm takes a level of detail)

    // names made from file names
    std::string dashed = write_file("my-shape.v2.isf", isf::test::read_text(kSphere));
    Run n = isfc({"compile", dashed, "-o", d + "/a.o"});
    REQUIRE(n.status == 0);
    CHECK(has(n.err, "isf_aot_my_shape_v2;"));
    check_object(d + "/a.o", "my_shape_v2");
    std::string digit = write_file("3d.isf", isf::test::read_text(kSphere));
    Run n2 = isfc({"compile", digit, "-o", d + "/b.o"});
    REQUIRE(n2.status == 0);
    check_object(d + "/b.o", "_3d");

    // compiling again replaces the object; nothing else is left in the directory
    REQUIRE(isfc({"compile", params, "-o", d + "/params.o", "-q"}).status == 0);
    check_object(d + "/params.o", "params");
    CHECK(listing(d) == (std::vector<std::string>{"a.o", "b.o", "cell-generic.o", "cell.o", "orbit.o", "params.o", "sphere.o"}));
}

TEST_CASE("isfc compile: a C program links the object with libisf_runtime alone", "[cli][compile]") {
    if (kSanitized) return; // (the runtime is built with the sanitizers; the program here is not)
    std::string d = fresh_dir("compile-link");
    std::string params = isf::test::source_path("examples/params.isf");
    REQUIRE(isfc({"compile", params, "-o", d + "/surface.o", "--name", "ripple", "-q"}).status == 0);
    std::ofstream(d + "/main.c") << R"(#include "isf/isf.h"
#include "isf/kernel.h"
#include <stdio.h>
extern const isf_aot_surface isf_aot_ripple;
int main(void) {
    const isf_aot_surface *s = &isf_aot_ripple;
    double p[3] = {0.3, -0.7, 0.9}, out[4];
    ((isf_point_fn)s->point)(p, s->param_defaults, out);
    printf("f(%.17g, %.17g, %.17g) = %.17g\n", p[0], p[1], p[2], out[0]);
    printf("gradient = (%.17g, %.17g, %.17g)\n", out[1], out[2], out[3]);
    printf("%s %u %s=%g eye %g\n", s->name, s->nparams, s->param_names[1], s->param_defaults[1], s->scene.eye[2]);
    return s->abi == ISF_AOT_ABI && ((isf_value_fn)s->value)(p, s->param_defaults) == out[0] ? 0 : 1;
}
)";
    // a position-independent executable (the default of Debian's gcc), linked without LLVM
    std::string cc = std::string(ISF_C_COMPILER) + " -std=c11 -Wall -fPIE -pie -I" + quote(ISF_RUNTIME_INCLUDE) + " " +
                     quote(d + "/main.c") + " " + quote(d + "/surface.o") + " " + quote(ISF_RUNTIME_LIB) +
                     " -lm -lpthread -o " + quote(d + "/app");
    int status = -1;
    std::string log = sh(cc, &status);
    INFO(cc << "\n" << log);
    REQUIRE(status == 0);
    CHECK(log.empty()); // no warning either (an executable stack, ...)
    CHECK_FALSE(has(sh("ldd " + quote(d + "/app")), "LLVM"));
    std::string out = sh(quote(d + "/app"), &status);
    CHECK(status == 0);
    Run e = isfc({"eval", params, "0.3", "-0.7", "0.9"});
    REQUIRE(e.status == 0);
    std::vector<std::string> want = lines(e.out), got = lines(out);
    REQUIRE(got.size() == 3);
    REQUIRE(want.size() >= 2);
    CHECK(got[0] == want[0]);
    CHECK(got[1] == want[1]);
    CHECK(got[2] == "ripple 3 wobble=0.08 eye -3.8");
    // and a shared library
    std::string so = sh(std::string(ISF_C_COMPILER) + " -shared -o " + quote(d + "/libripple.so") + " " +
                            quote(d + "/surface.o") + " " + quote(ISF_RUNTIME_LIB) + " -lm",
                        &status);
    INFO(so);
    CHECK(status == 0);
}

TEST_CASE("isfc compile: an application renders the object through isf.h as isfc render does", "[cli][compile]") {
    if (kSanitized) return; // (as above)
    std::string d = fresh_dir("compile-render");
    std::string cellular = isf::test::source_path("examples/paper/fig8_cellular.isf");
    REQUIRE(isfc({"compile", cellular, "-o", d + "/cellular.o", "-q"}).status == 0);
    std::ofstream(d + "/render.c") << R"(#include "isf/isf.h"
#include <stdio.h>
extern const isf_aot_surface isf_aot_fig8_cellular;
int main(int argc, char **argv) {
    isf_surface *s;
    isf_renderer *r;
    if (argc != 2 || isf_surface_from_aot(&isf_aot_fig8_cellular, &s) != ISF_OK) return 1;
    if (isf_surface_set_param(s, "amplitude", 0.2) != ISF_OK || isf_surface_set_image_size(s, 64, 48) != ISF_OK) return 2;
    if (isf_renderer_new(s, NULL, &r) != ISF_OK) {
        fprintf(stderr, "%s\n", isf_surface_error(s));
        return 3;
    }
    int done = 0;
    if (isf_renderer_run(r, 0, 0, &done) != ISF_OK || !done) return 4;
    if (isf_renderer_write_image(r, argv[1], ISF_BUFFER_SHADE) != ISF_OK) {
        fprintf(stderr, "%s\n", isf_renderer_error(r));
        return 5;
    }
    isf_renderer_destroy(r);
    isf_surface_destroy(s);
    return 0;
}
)";
    std::string cc = std::string(ISF_C_COMPILER) + " -std=c11 -Wall -I" + quote(ISF_RUNTIME_INCLUDE) + " " +
                     quote(d + "/render.c") + " " + quote(d + "/cellular.o") + " " + quote(ISF_RUNTIME_LIB) +
                     " -lm -lpthread -o " + quote(d + "/render");
    int status = -1;
    std::string log = sh(cc, &status);
    INFO(cc << "\n" << log);
    REQUIRE(status == 0);
    std::string out = sh(quote(d + "/render") + " " + quote(d + "/aot.pfm"), &status);
    INFO(out);
    REQUIRE(status == 0);
    Run jit = isfc({"render", cellular, "-o", d + "/jit.pfm", "--param", "amplitude=0.2", "--width", "64", "--height", "48", "-q"});
    REQUIRE(jit.status == 0);
    // the same kernels, the same renderer: the same floats
    std::string a = isf::test::read_text(d + "/aot.pfm"), b = isf::test::read_text(d + "/jit.pfm");
    CHECK(a.size() > 64 * 48 * 12);
    CHECK(a == b);
}
