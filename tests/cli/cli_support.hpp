// Shared by the command-line tests: run isfc (under `timeout 60`) and capture what it prints.
#pragma once
#include <catch2/catch.hpp>

#include "support.hpp"

#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

// A scratch directory for this process (removed at exit).
const std::string& scratch() {
    static const std::string dir = [] {
        char tmpl[] = "/tmp/isfc-cli-XXXXXX";
        const char* d = mkdtemp(tmpl);
        if (!d) throw std::runtime_error("mkdtemp failed");
        std::string s = d;
        static struct Cleanup {
            std::string dir;
            ~Cleanup() {
                if (!dir.empty()) std::system(("rm -rf '" + dir + "'").c_str());
            }
        } cleanup{s};
        return s;
    }();
    return dir;
}

inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

struct Run {
    int status = -1; // the exit status of isfc (124: the timeout hit)
    std::string out, err;
};

inline Run isfc(std::initializer_list<std::string> args) {
    const std::string& d = scratch();
    std::string cmd = "timeout 60 " + quote(ISFC_PATH);
    for (const std::string& a : args) cmd += " " + quote(a);
    cmd += " > " + quote(d + "/stdout") + " 2> " + quote(d + "/stderr") + " < /dev/null";
    int w = std::system(cmd.c_str());
    Run r;
    r.status = w != -1 && WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    r.out = isf::test::read_text(d + "/stdout");
    r.err = isf::test::read_text(d + "/stderr");
    return r;
}

inline std::string write_file(const std::string& name, const std::string& text) {
    std::string path = scratch() + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

const std::string kSphere = isf::test::source_path("examples/sphere.isf");

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

inline size_t count_lines_starting(const std::string& s, const std::string& prefix) {
    size_t n = 0, pos = 0;
    while (pos < s.size()) {
        size_t nl = s.find('\n', pos);
        if (nl == std::string::npos) nl = s.size();
        if (s.compare(pos, prefix.size(), prefix) == 0) n++;
        pos = nl + 1;
    }
    return n;
}

// A usage error: status 2, one message on stderr (and the hint), nothing on stdout.
inline void check_usage_error(const Run& r, const std::string& message) {
    INFO("stderr: " << r.err);
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK(r.err.rfind("isfc: error: ", 0) == 0);
    CHECK(has(r.err, message));
    CHECK(has(r.err, "isfc --help"));
}

} // namespace
