// Shared by the command-line tests: run isfc (under `timeout 60`) and capture what it prints.
#pragma once
#include <catch2/catch.hpp>

#include "support.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <dirent.h>
#include <fstream>
#include <initializer_list>
#include <string>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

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

// isfc run in dir (when given), under an address-space limit of vmem_kib KiB (when given; never under
// AddressSanitizer, whose shadow memory needs terabytes of address space).
inline Run isfc_in(const std::vector<std::string>& args, const std::string& dir = "", uint64_t vmem_kib = 0) {
    const std::string& d = scratch();
    std::string cmd;
    if (!dir.empty()) cmd += "cd " + quote(dir) + " && ";
    if (vmem_kib && !kSanitized) cmd += "ulimit -v " + std::to_string(vmem_kib) + " && ";
    // (never a window: the tests that want one start their own X server)
    cmd += "timeout 60 env -u DISPLAY -u WAYLAND_DISPLAY " + quote(ISFC_PATH);
    for (const std::string& a : args) cmd += " " + quote(a);
    cmd += " > " + quote(d + "/stdout") + " 2> " + quote(d + "/stderr") + " < /dev/null";
    int w = std::system(("bash -c " + quote(cmd)).c_str());
    Run r;
    r.status = w != -1 && WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    r.out = isf::test::read_text(d + "/stdout");
    r.err = isf::test::read_text(d + "/stderr");
    return r;
}

inline Run isfc(std::initializer_list<std::string> args) { return isfc_in(std::vector<std::string>(args)); }

inline bool exists(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
}

// The names in a directory (no . and ..), sorted.
inline std::vector<std::string> listing(const std::string& dir) {
    std::vector<std::string> out;
    if (DIR* d = opendir(dir.c_str())) {
        while (dirent* e = readdir(d))
            if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") out.push_back(e->d_name);
        closedir(d);
    }
    std::sort(out.begin(), out.end());
    return out;
}

// An empty directory NAME in the scratch directory.
inline std::string fresh_dir(const std::string& name) {
    std::string d = scratch() + "/" + name;
    std::system(("rm -rf " + quote(d) + " && mkdir -p " + quote(d)).c_str());
    return d;
}

inline std::string write_file(const std::string& name, const std::string& text) {
    std::string path = scratch() + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

const std::string kSphere = isf::test::source_path("examples/sphere.isf");

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// How many times part occurs in s.
inline size_t count(const std::string& s, const std::string& part) {
    size_t n = 0;
    for (size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) n++;
    return n;
}

// Waits until done() holds (polling every 50 ms), for at most seconds: a deadline that turns a hang
// into a failure, not a timing.
template <class F> bool wait_for(F done, double seconds = 60) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return done();
}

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
