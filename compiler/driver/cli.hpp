// The command line of isfc: options, their values, and the errors of a wrong command line (exit 2).
#pragma once
#include "frontend.hpp"

#include <cstdint>
#include <initializer_list>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace isf::cli {

struct UsageError {
    std::string msg;
};
[[noreturn]] void usage_error(const std::string& msg);

// A finite number (underflow to a subnormal or zero is fine; overflow is not).
bool parse_double(const std::string& s, double& v);
// A whole number 0 <= n <= max.
bool parse_uint(const std::string& s, uint64_t max, uint64_t& v);

struct Args {
    std::string command;
    std::vector<std::string> positional;
    std::vector<std::pair<std::string, std::string>> options; // in order; flags have ""
    bool color = false;

    bool has(const std::string& name) const;
    // the last value of a value option, or def
    std::string value(const std::string& name, const std::string& def = "") const;
    std::vector<std::string> values(const std::string& name) const;
    // Rejects the options that the command does not take.
    void only(std::initializer_list<const char*> allowed) const;
    double number(const std::string& name, double def, double lo, double hi) const;
    uint64_t count(const std::string& name, uint64_t def, uint64_t max) const;
    // --threads N: 1 to ISF_MAX_THREADS, or 0 (one a core) without it; a usage error otherwise.
    int threads() const;
};

Args parse_args(int argc, char** argv);

// Compiles FILE (positional[0]); prints diagnostics; returns null on errors (after printing them).
std::unique_ptr<FrontendResult> front(const Args& a, const FrontendOptions& opt = {});
// The graph's param values with the --param NAME=VALUE overrides; false (after a message) on an unknown name.
bool param_values(const Graph& g, const Args& a, std::vector<double>& out);
// Reads a whole file; false with err.
bool read_file(const std::string& path, std::string& text, std::string& err);

int cmd_render(const Args& a);
int cmd_import(const Args& a);
int cmd_compile(const Args& a);
int cmd_compare(const Args& a);
int cmd_preview(const Args& a);
int cmd_repl(const Args& a);

} // namespace isf::cli
