#include "cli.hpp"

#include "lang/vm.hpp"

#include "isf/render.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>

namespace isf::cli {

void usage_error(const std::string& msg) { throw UsageError{msg}; }

bool parse_double(const std::string& s, double& v) {
    if (s.empty() || std::isspace(uint8_t(s[0]))) return false;
    char* end = nullptr;
    errno = 0;
    v = std::strtod(s.c_str(), &end);
    return end && *end == '\0' && std::isfinite(v);
}

bool parse_uint(const std::string& s, uint64_t max, uint64_t& v) {
    if (s.empty() || s.size() > 19) return false;
    uint64_t r = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
        r = r * 10 + uint64_t(c - '0');
    }
    if (r > max) return false;
    v = r;
    return true;
}

// Every option isfc knows: whether it takes a value, and what the value is (for messages).
struct OptionSpec {
    const char* name;
    const char* value; // nullptr: a flag
};
static const OptionSpec kOptions[] = {
    {"--timings", nullptr},       {"--after-each", nullptr},     {"-O", "a level from 0 to 3"},
    {"--radius", "a number"},     {"--param", "NAME=VALUE"},     {"-o", "an output path"},
    {"--width", "a number of pixels"}, {"--height", "a number of pixels"},
    {"--method", "progressive, raycast or reference"}, {"--max-iterations", "a number"}, {"--time-limit", "seconds"},
    {"--aov", "NAME=FILE"},       {"--snapshots", "a directory"}, {"--every", "a number of iterations"},
    {"--at", "a list of iterations"}, {"--stats", "a JSON file"}, {"--variance-every", "a number of iterations"},
    {"--leaf-depth", "pixels"},   {"--ray-tolerance", "pixels"},  {"-q", nullptr}, {"--all-octaves", nullptr}, {"--no-refine", nullptr},
    {"--quiet", nullptr},         {"--samples", "a number of samples per pixel side"},
    {"--json", "a JSON file"},    {"--max-nodes", "a number of operations"}, {"--compile-time-limit", "seconds"},
    {"--max-queue-mb", "a number of MiB"}, {"--preview-file", "an image path"}, {"--terminal", nullptr},
    {"--refresh", "milliseconds"}, {"--window", nullptr}, {"--no-preview", nullptr}, {"--max-snapshots", "a number of files"},    {"--refine-leaves", "0, 1 or 2"}, {"--color", nullptr},   {"--no-color", nullptr}, {"--no-prune", nullptr}, {"--no-batch", nullptr}, {"--no-band-leaves", nullptr},
    {"--threads", "a number of threads"}, {"--lod", "a number of pixel footprints"},
    {"--name", "a C identifier"}, {"--cpu", "generic or host"},
};

bool Args::has(const std::string& name) const {
    for (auto& [n, v] : options)
        if (n == name) return true;
    return false;
}
std::string Args::value(const std::string& name, const std::string& def) const {
    std::string r = def;
    for (auto& [n, v] : options)
        if (n == name) r = v;
    return r;
}
std::vector<std::string> Args::values(const std::string& name) const {
    std::vector<std::string> r;
    for (auto& [n, v] : options)
        if (n == name) r.push_back(v);
    return r;
}
void Args::only(std::initializer_list<const char*> allowed) const {
    for (auto& [n, v] : options) {
        bool ok = n == "--color" || n == "--no-color";
        // the compile limits go with every command that compiles a surface
        bool compiles = command == "check" || command == "emit-ir" || command == "emit-llvm" || command == "eval" ||
                        command == "render" || command == "preview" || command == "repl" || command == "compile";
        ok |= compiles && (n == "--max-nodes" || n == "--compile-time-limit");
        for (const char* o : allowed) ok |= n == o;
        if (!ok) usage_error("'" + command + "' does not take the option '" + n + "'");
    }
}
double Args::number(const std::string& name, double def, double lo, double hi) const {
    if (!has(name)) return def;
    std::string s = value(name);
    double v;
    if (!parse_double(s, v) || !(v >= lo && v <= hi)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "'%s' needs a number from %g to %g, not '%s'", name.c_str(), lo, hi, s.c_str());
        usage_error(buf);
    }
    return v;
}
uint64_t Args::count(const std::string& name, uint64_t def, uint64_t max) const {
    if (!has(name)) return def;
    std::string s = value(name);
    uint64_t v;
    if (!parse_uint(s, max, v)) usage_error("'" + name + "' needs a whole number from 0 to " + std::to_string(max) + ", not '" + s + "'");
    return v;
}

int Args::threads() const {
    uint64_t n = count("--threads", 0, ISF_MAX_THREADS);
    if (has("--threads") && n == 0)
        usage_error("'--threads' is 1 to " + std::to_string(ISF_MAX_THREADS) + " (without it: one a core)");
    return int(n);
}

Args parse_args(int argc, char** argv) {
    Args a;
    a.color = isatty(2);
    if (argc < 2) usage_error("no command given");
    a.command = argv[1];
    for (int i = 2; i < argc; i++) {
        std::string s = argv[i];
        bool looks_like_option = s.size() > 1 && s[0] == '-' && !std::isdigit(uint8_t(s[1])) && s[1] != '.';
        if (!looks_like_option) {
            a.positional.push_back(s);
            continue;
        }
        const OptionSpec* spec = nullptr;
        for (const OptionSpec& o : kOptions)
            if (s == o.name) spec = &o;
        if (!spec) usage_error("unknown option '" + s + "' for '" + a.command + "'");
        std::string v;
        if (spec->value) {
            if (i + 1 >= argc) usage_error("option '" + s + "' needs " + spec->value);
            v = argv[++i];
        }
        if (s == "--color") a.color = true;
        if (s == "--no-color") a.color = false;
        a.options.push_back({s, v});
    }
    return a;
}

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
    if (st.st_size > (64 << 20)) {
        err = "'" + path + "' is too large for a source file (" + std::to_string(st.st_size >> 20) +
              " MiB; the limit is 64 MiB)";
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        err = "cannot read '" + path + "': " + std::strerror(errno);
        return false;
    }
    text.assign(size_t(st.st_size), '\0');
    in.read(text.data(), st.st_size);
    if (!in) {
        err = "cannot read '" + path + "'";
        return false;
    }
    return true;
}

std::unique_ptr<FrontendResult> front(const Args& a, const FrontendOptions& opt) {
    if (a.positional.empty()) usage_error("'" + a.command + "' needs a FILE.isf");
    FrontendOptions o = opt;
    o.max_kernel_nodes = a.count("--max-nodes", o.max_kernel_nodes, o.lower.max_nodes);
    o.max_seconds = a.number("--compile-time-limit", o.max_seconds, 0, 1e6);
    const std::string& path = a.positional[0];
    std::string text, err;
    if (!read_file(path, text, err)) {
        std::fprintf(stderr, "isfc: error: %s\n", err.c_str());
        return nullptr;
    }
    // A peer model is translated to isf with the same line numbers, so that the diagnostics of
    // compile_source, which names the file by its path, point at the lines of the .vm file.
    if (is_vm_path(path)) {
        std::string isf;
        if (!vm_to_isf(path, text, isf, err)) {
            std::fputs(err.c_str(), stderr);
            return nullptr;
        }
        text = std::move(isf);
    }
    auto r = compile_source(path, text, o);
    std::string msgs = r->messages(a.color);
    if (!msgs.empty()) std::fputs(msgs.c_str(), stderr);
    if (!r->ok) return nullptr;
    return r;
}

bool param_values(const Graph& g, const Args& a, std::vector<double>& v) {
    v.clear();
    for (const auto& p : g.params) v.push_back(p.value);
    for (const std::string& spec : a.values("--param")) {
        size_t eq = spec.find('=');
        double x;
        if (eq == std::string::npos || eq == 0 || !parse_double(spec.substr(eq + 1), x))
            usage_error("'--param' takes NAME=VALUE with a finite number, not '" + spec + "'");
        std::string name = spec.substr(0, eq);
        bool found = false;
        for (size_t i = 0; i < g.params.size(); i++)
            if (g.params[i].name == name) v[i] = x, found = true;
        if (!found) {
            std::fprintf(stderr, "isfc: error: the surface has no param '%s'\n", name.c_str());
            return false;
        }
    }
    v = g.kernel_param_array(std::move(v)); // (the level of detail's, and a 0: never an empty array)
    return true;
}

} // namespace isf::cli
