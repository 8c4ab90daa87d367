// isfc: the isf compiler driver.
//   isfc check FILE [--timings]        parse, check and compile both kernels; exit 0 or diagnostics and 1
//   isfc emit-ir FILE [--after-each]   print the expression graph (after each pass)
//   isfc emit-llvm FILE [-O N]         print the optimised LLVM IR of both kernels
//   isfc eval FILE X Y Z [--radius R]  the point kernel (value, gradient) and the rAA range over a box
//   isfc render FILE -o OUT [...]      render (render.cpp)
//   isfc compare TEST.exr REF.exr      the error of one image set against another (compare.cpp)
//   isfc compile FILE -o OUT.o         the kernels and a descriptor ahead of time, an object file (compile.cpp)
// Exit status: 0 success, 1 errors in the input, 2 a wrong command line.
#include "cli.hpp"
#include "interp.hpp"
#include "jit.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#ifndef ISF_VERSION
#define ISF_VERSION "0.1.0"
#endif

using namespace isf;
using namespace isf::cli;

namespace {

const char* kUsage = R"(usage: isfc <command> [options]

commands:
  render FILE.isf -o OUT [options]  render the surface to an image (any format OpenImageIO writes:
                                    .png .exr .tif .pfm .jpg ...); see 'render options' below
  compare TEST.exr REF.exr [--json FILE]
                                    the error of a render against a reference (image sets written by
                                    render --aov all=FILE.exr): coverage, depth and shading error
  repl [FILE.isf] [--window | --terminal | --preview-file OUT.png | --no-preview] [--refresh MS] [--lod E]
                                    an interactive session: type definitions (each replaces the one of
                                    the same name) and commands (:help); the surface is recompiled and
                                    the live preview (a window when there is a display, else the top
                                    of the terminal) restarts after every change; errors keep the last
                                    good surface; :save writes the session as a file
  preview FILE.isf [--window] [--preview-file OUT.png] [--terminal] [--refresh MS] [--lod E]
                                    a live view while you edit FILE in your own editor: it renders
                                    progressively, shows the estimate every MS ms (default 200) in a
                                    window (a drag orbits, the wheel zooms, keys 1-4 pick the buffer)
                                    or the terminal and/or rewrites OUT.png, and reloads FILE when it
                                    changes (errors are printed; the last good image stays); Ctrl-C ends it
  import FILE.vm -o FILE.isf        translate a peer model (the .vm format of Fidget and MPR) to isf
  compile FILE.isf -o OUT.o [--name NAME] [--cpu generic|host] [-q]
                                    compile the kernels ahead of time: an object file with the three
                                    kernels and the constant isf_aot_NAME (an isf_aot_surface of isf.h:
                                    params, scene), to link with libisf_runtime alone (no LLVM at run
                                    time); NAME defaults to the file's base name; --cpu generic (the
                                    default) runs on any x86-64, host uses this machine's CPU
  check FILE.isf [--timings] [--threads N]
                                    check a file and compile its kernels (exit 0, or 1 with diagnostics);
                                    the kernels compile on N threads (default: every core)
  emit-ir FILE.isf [--after-each]   print the optimised expression graph (or the graph after every pass)
  emit-llvm FILE.isf [-O N]         print the optimised LLVM IR of the point and rAA kernels
  eval FILE.isf X Y Z [--radius R] [--param NAME=VALUE]...
                                    evaluate f and its gradient at (X, Y, Z), and its rAA range
                                    over the box of half-width R around it

render options:
  -o FILE                 the shaded image (required)
  --width W, --height H   override the scene's image size
  --method M              progressive (default), raycast (the baseline: one ray per pixel) or
                          reference (ground truth: the exact first intersection per pixel)
  --samples K             reference: average K x K rays per pixel in the shaded image (default 1)
  --max-iterations N      stop after N iterations (rays, for raycast) and write the current estimate
  --time-limit S          stop after S seconds and write the current estimate
  --aov NAME=FILE         also write an AOV: depth, normal, variance or coverage (repeatable);
                          float formats (.exr .pfm .tif) keep floats, others are scaled to 0..1;
                          all=FILE.exr writes the image set (every buffer, for isfc compare)
  --snapshots DIR         write the image every --every N iterations, or at --at N1,N2,... (and at the end)
  --stats FILE.json       write the render statistics
  --variance-every N      record the top-of-queue variance every N iterations (into the stats)
  --leaf-depth P          progressive: a leaf cell is at most P pixel footprints deep (default 1; 0: the paper's rule)
  --refine-leaves N       progressive: shade a leaf at its centre (0, the paper), where its pixel's ray
                          meets the surface near it (1), or also decide the others by a ray test, so
                          that the finished image has no dilation (2, the default)
  --ray-tolerance P       raycast: isolate roots to P pixel footprints before refining (default 1/16)
  --param NAME=VALUE      set a param (repeatable)
  --max-queue-mb M        the most memory the progressive renderer's cell queue may take (default
                          1024, or 8 cells a pixel when fewer); cells that do not fit stay at their
                          coarser level, and isfc says so
  --max-snapshots N       write at most N snapshot files (default 1000; the last is the final state)
  --all-octaves           evaluate every octave of fractal noise in rAA (no skipping; to compare)
  --no-refine             bound Perlin and sparse noise in rAA without their second-order forms
                          (wider ranges, the same surface; to compare)
  --no-prune              evaluate the whole surface in every cell and ray interval (no
                          specialisation of min, max and select; to compare: the image is the same)
  --no-batch              test one cell or ray interval a kernel call (no batches of cells or
                          rays; to compare: the image and the counters are the same)
  --no-band-leaves        refine every cell down to a pixel (no cell whose range shows a thin
                          sheet across it is finished pixel by pixel at once; to compare)
  --threads N             refine on N threads (1 to 64; default: one a core); the finished image
                          is the same for any N
  --lod E                 a level of detail: drop the octaves of fractal noise (fbm, turbulence,
                          ridged) whose wavelength is below E pixel footprints at the point's depth,
                          for their mean (default 0: off, the exact surface; also for preview and
                          repl); the surface moves by at most the dropped amplitude over |grad f|
  -q, --quiet             no progress bar (there is none when stderr is not a terminal)

compile limits (every command that compiles a surface):
  --max-nodes N           the most operations the optimised surface may have (default 50000, at
                          most 2000000: kernels grow slower to compile than linearly)
  --compile-time-limit S  give up compiling after S seconds (default 60; 0: no limit)

options:
  --help, -h       this text
  --version        print the version
  --color / --no-color   colour diagnostics (default: when stderr is a terminal)

exit status: 0 success, 1 errors in the input (or a failed write), 2 a wrong command line
)";

int cmd_check(const Args& a) {
    a.only({"--timings", "--threads"});
    if (a.positional.size() > 1) usage_error("'check' takes one FILE");
    int threads = a.threads();
    auto t0 = std::chrono::steady_clock::now();
    auto r = front(a);
    if (!r) return 1;
    std::string err;
    auto jit = Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    Kernels k;
    JitTimings jt;
    JitOptions jo;
    jo.threads = threads;
    if (!jit->compile(r->graph, k, err, &jt, jo)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    double total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (a.has("--timings")) {
        const auto& t = r->timings;
        std::printf("%s: ok: %zu graph nodes, %zu params\n", a.positional[0].c_str(), r->graph.size(), r->graph.params.size());
        std::printf("  parse     %8.3f ms\n", t.parse_ms);
        std::printf("  resolve   %8.3f ms\n", t.resolve_ms);
        std::printf("  lower     %8.3f ms\n", t.lower_ms);
        std::printf("  passes    %8.3f ms\n", t.passes_ms);
        std::printf("  ir build  %8.3f ms\n", jt.build_ms);
        std::printf("  optimise  %8.3f ms   (LLVM O2, %s)\n", jt.optimize_ms, jit->cpu().c_str());
        std::printf("  jit       %8.3f ms   (codegen and link of the kernels)\n", jt.codegen_ms);
        std::printf("  compile   %8.3f ms   (the three above, on %d compile thread%s)\n", jt.wall_ms,
                    jt.threads, jt.threads == 1 ? "" : "s");
        std::printf("  total     %8.3f ms\n", total);
    }
    return 0;
}

int cmd_emit_ir(const Args& a) {
    a.only({"--after-each"});
    if (a.positional.size() > 1) usage_error("'emit-ir' takes one FILE");
    FrontendOptions opt;
    bool each = a.has("--after-each");
    if (each)
        opt.after_each = [](const char* pass, const Graph& g) {
            std::printf("; ---- after %s: %zu nodes ----\n%s", pass, g.size(), print_graph(g).c_str());
        };
    auto r = front(a, opt);
    if (!r) return 1;
    if (!each) std::fputs(print_graph(r->graph).c_str(), stdout);
    return 0;
}

int cmd_emit_llvm(const Args& a) {
    a.only({"-O"});
    if (a.positional.size() > 1) usage_error("'emit-llvm' takes one FILE");
    int level = 2;
    if (a.has("-O")) {
        std::string v = a.value("-O");
        if (v.size() != 1 || v[0] < '0' || v[0] > '3') usage_error("'-O' takes a level from 0 to 3, not '" + v + "'");
        level = v[0] - '0';
    }
    auto r = front(a);
    if (!r) return 1;
    std::string err, ir;
    auto jit = Jit::create(err);
    if (!jit || !jit->emit_llvm(r->graph, ir, err, {level})) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    std::fputs(ir.c_str(), stdout);
    return 0;
}

int cmd_eval(const Args& a) {
    a.only({"--radius", "--param"});
    if (a.positional.size() != 4) usage_error("'eval' takes FILE X Y Z");
    double p[3];
    for (int i = 0; i < 3; i++)
        if (!parse_double(a.positional[1 + i], p[i])) usage_error("'" + a.positional[1 + i] + "' is not a finite number");
    double radius = 0;
    if (a.has("--radius")) {
        std::string v = a.value("--radius");
        if (!parse_double(v, radius) || radius < 0) usage_error("'--radius' needs a non-negative number, not '" + v + "'");
    }
    for (const std::string& spec : a.values("--param")) {
        size_t eq = spec.find('=');
        double x;
        if (eq == std::string::npos || eq == 0 || !parse_double(spec.substr(eq + 1), x))
            usage_error("'--param' takes NAME=VALUE with a finite number, not '" + spec + "'");
    }
    auto r = front(a);
    if (!r) return 1;
    std::vector<double> params;
    if (!param_values(r->graph, a, params)) return 1;
    std::string err;
    auto jit = Jit::create(err);
    Kernels k;
    if (!jit || !jit->compile(r->graph, k, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    double out[4];
    k.point(p, params.data(), out);
    std::printf("f(%.17g, %.17g, %.17g) = %.17g\n", p[0], p[1], p[2], out[0]);
    std::printf("gradient = (%.17g, %.17g, %.17g)\n", out[1], out[2], out[3]);
    isf_raa xyz[3];
    for (int i = 0; i < 3; i++) {
        xyz[i] = {p[i], 0, 0, 0, 0, 0, 0};
        if (i == 0) xyz[i].u = radius;
        if (i == 1) xyz[i].v = radius;
        if (i == 2) xyz[i].t = radius;
    }
    isf_raa z;
    k.raa(xyz, params.data(), &z);
    double lo, hi;
    isf_raa_range(&z, &lo, &hi);
    std::printf("rAA over the box of half-width %g: [%.17g, %.17g]  (centre %.17g, radius %.17g)\n", radius, lo, hi, z.c,
                isf_raa_radius(&z));
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    try {
        if (argc >= 2 && (!std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help"))) {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (argc >= 2 && !std::strcmp(argv[1], "--version")) {
            std::printf("isfc %s (LLVM 19 ORC JIT)\n", ISF_VERSION);
            return 0;
        }
        Args a = parse_args(argc, argv);
        if (a.command == "check") return cmd_check(a);
        if (a.command == "emit-ir") return cmd_emit_ir(a);
        if (a.command == "emit-llvm") return cmd_emit_llvm(a);
        if (a.command == "eval") return cmd_eval(a);
        if (a.command == "render") return cmd_render(a);
        if (a.command == "import") return cmd_import(a);
        if (a.command == "compile") return cmd_compile(a);
        if (a.command == "compare") return cmd_compare(a);
        if (a.command == "preview") return cmd_preview(a);
        if (a.command == "repl") return cmd_repl(a);
        usage_error("unknown command '" + a.command + "'");
    } catch (const UsageError& e) {
        std::fprintf(stderr, "isfc: error: %s\n(run 'isfc --help' for usage)\n", e.msg.c_str());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "isfc: internal error: %s\n", e.what());
        return 1;
    }
}
