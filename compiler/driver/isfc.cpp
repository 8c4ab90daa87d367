// isfc: the isf compiler driver.
//   isfc check FILE [--timings]       parse, check and compile both kernels; exit 0 or diagnostics and 1
//   isfc emit-ir FILE [--after-each]  print the expression graph (after each pass)
//   isfc emit-llvm FILE               print the optimised LLVM IR of both kernels
//   isfc eval FILE X Y Z [--radius R] the point kernel (value, gradient) and the rAA range over a box
// Exit status: 0 success, 1 errors in the input, 2 a wrong command line.
#include "frontend.hpp"
#include "interp.hpp"
#include "jit.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#ifndef ISF_VERSION
#define ISF_VERSION "0.1.0"
#endif

namespace {

const char* kUsage = R"(usage: isfc <command> [options]

commands:
  check FILE.isf [--timings]        check a file and compile both kernels (exit 0, or 1 with diagnostics)
  emit-ir FILE.isf [--after-each]   print the optimised expression graph (or the graph after every pass)
  emit-llvm FILE.isf [-O N]         print the optimised LLVM IR of the point and rAA kernels
  eval FILE.isf X Y Z [--radius R] [--param NAME=VALUE]...
                                    evaluate f and its gradient at (X, Y, Z), and its rAA range
                                    over the box of half-width R around it

options:
  --help, -h       this text
  --version        print the version
  --color / --no-color   colour diagnostics (default: when stderr is a terminal)

exit status: 0 success, 1 errors in the input, 2 a wrong command line
)";

struct UsageError {
    std::string msg;
};

[[noreturn]] void usage_error(const std::string& msg) { throw UsageError{msg}; }

bool color_default() { return isatty(2); }

// Reads a whole file; "" and an error message on failure.
bool read_file(const std::string& path, std::string& text, std::string& err) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) {
        err = "cannot read '" + path + "': " + std::strerror(errno);
        return false;
    }
    if (S_ISDIR(st.st_mode)) {
        err = "cannot read '" + path + "': it is a directory";
        return false;
    }
    if (!S_ISREG(st.st_mode)) {
        err = "cannot read '" + path + "': not a regular file";
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        err = "cannot read '" + path + "': " + std::strerror(errno);
        return false;
    }
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0) {
        err = "cannot read '" + path + "': not a regular file";
        return false;
    }
    if (size > (64 << 20)) {
        err = "'" + path + "' is too large for a source file (" + std::to_string(size >> 20) + " MiB; the limit is 64 MiB)";
        return false;
    }
    in.seekg(0);
    text.assign(size_t(size), '\0');
    in.read(text.data(), size);
    if (!in) {
        err = "cannot read '" + path + "'";
        return false;
    }
    return true;
}

// A finite number (underflow to a subnormal or zero is fine; overflow is not).
bool parse_double(const std::string& s, double& v) {
    if (s.empty() || std::isspace(uint8_t(s[0]))) return false;
    char* end = nullptr;
    errno = 0;
    v = std::strtod(s.c_str(), &end);
    return end && *end == '\0' && std::isfinite(v);
}

struct Args {
    std::string command;
    std::vector<std::string> given; // the options given, to reject those the command does not take
    std::vector<std::string> positional;
    bool timings = false, after_each = false;
    int opt_level = 2;
    double radius = 0;
    std::vector<std::pair<std::string, double>> params;
    bool color = color_default();
};

Args parse_args(int argc, char** argv) {
    Args a;
    if (argc < 2) usage_error("no command given");
    a.command = argv[1];
    for (int i = 2; i < argc; i++) {
        std::string s = argv[i];
        auto value = [&](const char* what) -> std::string {
            if (i + 1 >= argc) usage_error("option '" + s + "' needs " + what);
            return argv[++i];
        };
        if (s.size() > 1 && s[0] == '-' && !std::isdigit(uint8_t(s[1])) && s[1] != '.') a.given.push_back(s);
        if (s == "--timings") a.timings = true;
        else if (s == "--after-each") a.after_each = true;
        else if (s == "--color") a.color = true;
        else if (s == "--no-color") a.color = false;
        else if (s == "-O") {
            std::string v = value("a level from 0 to 3");
            if (v.size() != 1 || v[0] < '0' || v[0] > '3') usage_error("'-O' takes a level from 0 to 3, not '" + v + "'");
            a.opt_level = v[0] - '0';
        } else if (s == "--radius") {
            std::string v = value("a number");
            if (!parse_double(v, a.radius) || a.radius < 0) usage_error("'--radius' needs a non-negative number, not '" + v + "'");
        } else if (s == "--param") {
            std::string v = value("NAME=VALUE");
            size_t eq = v.find('=');
            double x;
            if (eq == std::string::npos || eq == 0 || !parse_double(v.substr(eq + 1), x))
                usage_error("'--param' takes NAME=VALUE with a finite number, not '" + v + "'");
            a.params.push_back({v.substr(0, eq), x});
        } else if (s.size() > 1 && s[0] == '-' && !(s.size() > 1 && (std::isdigit(uint8_t(s[1])) || s[1] == '.'))) {
            usage_error("unknown option '" + s + "' for '" + a.command + "'");
        } else {
            a.positional.push_back(s);
        }
    }
    return a;
}

struct Compiled {
    std::unique_ptr<isf::FrontendResult> front;
};

// Compiles FILE; prints diagnostics; returns null on errors.
std::unique_ptr<isf::FrontendResult> front(const Args& a, const isf::FrontendOptions& opt = {}) {
    if (a.positional.empty()) usage_error("'" + a.command + "' needs a FILE.isf");
    const std::string& path = a.positional[0];
    std::string text, err;
    if (!read_file(path, text, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return nullptr;
    }
    auto r = isf::compile_source(path, text, opt);
    std::string msgs = r->messages(a.color);
    if (!msgs.empty()) std::fputs(msgs.c_str(), stderr);
    if (!r->ok) return nullptr;
    return r;
}

std::vector<double> param_values(const isf::Graph& g, const Args& a, bool& ok) {
    std::vector<double> v;
    for (const auto& p : g.params) v.push_back(p.value);
    ok = true;
    for (const auto& [name, value] : a.params) {
        bool found = false;
        for (size_t i = 0; i < g.params.size(); i++)
            if (g.params[i].name == name) v[i] = value, found = true;
        if (!found) {
            std::fprintf(stderr, "isfc: error: the surface has no param '%s'\n", name.c_str());
            ok = false;
        }
    }
    return v;
}

// Rejects the options that the command does not take.
void only_options(const Args& a, std::initializer_list<const char*> allowed) {
    for (const std::string& g : a.given) {
        bool ok = g == "--color" || g == "--no-color";
        for (const char* o : allowed) ok |= g == o;
        if (!ok) usage_error("'" + a.command + "' does not take the option '" + g + "'");
    }
}

int cmd_check(const Args& a) {
    only_options(a, {"--timings"});
    if (a.positional.size() > 1) usage_error("'check' takes one FILE");
    auto t0 = std::chrono::steady_clock::now();
    auto r = front(a);
    if (!r) return 1;
    std::string err;
    auto jit = isf::Jit::create(err);
    if (!jit) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    isf::Kernels k;
    isf::JitTimings jt;
    if (!jit->compile(r->graph, k, err, &jt)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    double total = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (a.timings) {
        const auto& t = r->timings;
        std::printf("%s: ok: %zu graph nodes, %zu params\n", a.positional[0].c_str(), r->graph.size(), r->graph.params.size());
        std::printf("  parse     %8.3f ms\n", t.parse_ms);
        std::printf("  resolve   %8.3f ms\n", t.resolve_ms);
        std::printf("  lower     %8.3f ms\n", t.lower_ms);
        std::printf("  passes    %8.3f ms\n", t.passes_ms);
        std::printf("  ir build  %8.3f ms\n", jt.build_ms);
        std::printf("  optimise  %8.3f ms   (LLVM O2, %s)\n", jt.optimize_ms, jit->cpu().c_str());
        std::printf("  jit       %8.3f ms   (codegen and link of both kernels)\n", jt.codegen_ms);
        std::printf("  total     %8.3f ms\n", total);
    }
    return 0;
}

int cmd_emit_ir(const Args& a) {
    only_options(a, {"--after-each"});
    if (a.positional.size() > 1) usage_error("'emit-ir' takes one FILE");
    isf::FrontendOptions opt;
    if (a.after_each)
        opt.after_each = [](const char* pass, const isf::Graph& g) {
            std::printf("; ---- after %s: %zu nodes ----\n%s", pass, g.size(), isf::print_graph(g).c_str());
        };
    auto r = front(a, opt);
    if (!r) return 1;
    if (!a.after_each) std::fputs(isf::print_graph(r->graph).c_str(), stdout);
    return 0;
}

int cmd_emit_llvm(const Args& a) {
    only_options(a, {"-O"});
    if (a.positional.size() > 1) usage_error("'emit-llvm' takes one FILE");
    auto r = front(a);
    if (!r) return 1;
    std::string err, ir;
    auto jit = isf::Jit::create(err);
    if (!jit || !jit->emit_llvm(r->graph, ir, err, {a.opt_level})) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return 1;
    }
    std::fputs(ir.c_str(), stdout);
    return 0;
}

int cmd_eval(const Args& a) {
    only_options(a, {"--radius", "--param"});
    if (a.positional.size() != 4) usage_error("'eval' takes FILE X Y Z");
    double p[3];
    for (int i = 0; i < 3; i++)
        if (!parse_double(a.positional[1 + i], p[i])) usage_error("'" + a.positional[1 + i] + "' is not a finite number");
    auto r = front(a);
    if (!r) return 1;
    bool ok;
    std::vector<double> params = param_values(r->graph, a, ok);
    if (!ok) return 1;
    std::string err;
    auto jit = isf::Jit::create(err);
    isf::Kernels k;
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
        xyz[i] = {p[i], 0, 0, 0, 0};
        if (i == 0) xyz[i].u = a.radius;
        if (i == 1) xyz[i].v = a.radius;
        if (i == 2) xyz[i].t = a.radius;
    }
    isf_raa z;
    k.raa(xyz, params.data(), &z);
    double lo, hi;
    isf_raa_range(&z, &lo, &hi);
    std::printf("rAA over the box of half-width %g: [%.17g, %.17g]  (centre %.17g, radius %.17g)\n", a.radius, lo, hi, z.c,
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
        usage_error("unknown command '" + a.command + "'");
    } catch (const UsageError& e) {
        std::fprintf(stderr, "isfc: error: %s\n(run 'isfc --help' for usage)\n", e.msg.c_str());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "isfc: internal error: %s\n", e.what());
        return 1;
    }
}
