// Test support: a private X server (Xvfb) for one test, programs run against it, and screenshots of its
// screen (xwd's XWD output, parsed here into 8-bit RGB).  Header-only, no X11 library: the tests talk to
// the server only through Xvfb, xwd and the other X programs they run (xdotool, xwininfo).
//
//   isf::test::Xvfb x(96, 64);          // Xvfb :N -screen 0 96x64x24 -nolisten tcp, N free in 90..190
//   REQUIRE(x.ok()); ... x.display() ... // ":N", for DISPLAY
//   isf::test::Screenshot s;
//   REQUIRE(x.screenshot(s) == "");     // s.width x s.height, s.rgb: 3 bytes a pixel, row 0 at the top
//
// The display tests need Xvfb and xwd (scripts/setup.sh installs them): display_tools_missing() says which
// is missing, and a test fails with that, unless ISF_NO_DISPLAY_TESTS=1 (display_tests_disabled()) asks
// to skip them.
#pragma once
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace isf::test {

// The path of the executable `name` found in PATH, or "".
inline std::string find_program(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::string p = path && *path ? path : "/usr/local/bin:/usr/bin:/bin";
    for (size_t at = 0; at <= p.size();) {
        size_t end = p.find(':', at);
        if (end == std::string::npos) end = p.size();
        std::string dir = p.substr(at, end - at);
        std::string f = (dir.empty() ? std::string(".") : dir) + "/" + name;
        if (::access(f.c_str(), X_OK) == 0) return f;
        at = end + 1;
    }
    return "";
}

// ISF_NO_DISPLAY_TESTS=1: the display tests are skipped (with a warning) instead of failing.
inline bool display_tests_disabled() {
    const char* v = std::getenv("ISF_NO_DISPLAY_TESTS");
    return v && std::string(v) == "1";
}

// Why the display tests cannot run here ("" when they can).
inline std::string display_tools_missing() {
    std::string why;
    if (find_program("Xvfb").empty()) why += "Xvfb is not installed (package xvfb); ";
    if (find_program("xwd").empty()) why += "xwd is not installed (package x11-apps); ";
    if (!why.empty())
        why += "run scripts/setup.sh (or set ISF_NO_DISPLAY_TESTS=1 to skip the tests that need a display)";
    return why;
}

// A screenshot: 8-bit RGB, row 0 at the top.
struct Screenshot {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb; // 3 bytes a pixel
    const uint8_t* at(int x, int y) const { return &rgb[3 * (size_t(y) * width + x)]; }
};

// Parses an XWD file (xwd's format, version 7: a big-endian header of 25 32-bit words, the window's
// name, the colour map, then the pixels in the server's byte order) of a ZPixmap with 24 or 32 bits a
// pixel and channel masks (TrueColor or DirectColor).  Returns "" or what is wrong with it.
inline std::string parse_xwd(const std::string& data, Screenshot& out) {
    enum {
        kHeaderSize, kFileVersion, kPixmapFormat, kPixmapDepth, kPixmapWidth, kPixmapHeight, kXOffset, kByteOrder,
        kBitmapUnit, kBitmapBitOrder, kBitmapPad, kBitsPerPixel, kBytesPerLine, kVisualClass, kRedMask, kGreenMask,
        kBlueMask, kBitsPerRgb, kColormapEntries, kNColors, kWindowWidth, kWindowHeight, kWindowX, kWindowY,
        kBorderWidth, kFields
    };
    auto u8 = [&](size_t i) { return uint32_t(uint8_t(data[i])); };
    auto be32 = [&](size_t i) { return u8(i) << 24 | u8(i + 1) << 16 | u8(i + 2) << 8 | u8(i + 3); };
    if (data.size() < 4 * kFields) return "XWD: " + std::to_string(data.size()) + " bytes, shorter than its header";
    uint32_t h[kFields];
    for (int i = 0; i < kFields; i++) h[i] = be32(4 * size_t(i));
    if (h[kFileVersion] != 7) return "XWD: file version " + std::to_string(h[kFileVersion]) + ", not 7";
    if (h[kHeaderSize] < 4 * kFields) return "XWD: header size " + std::to_string(h[kHeaderSize]);
    if (h[kPixmapFormat] != 2) return "XWD: pixmap format " + std::to_string(h[kPixmapFormat]) + ", not ZPixmap (2)";
    uint32_t bpp = h[kBitsPerPixel];
    if (bpp != 24 && bpp != 32) return "XWD: " + std::to_string(bpp) + " bits per pixel (24 or 32 expected)";
    if (h[kVisualClass] != 4 && h[kVisualClass] != 5)
        return "XWD: visual class " + std::to_string(h[kVisualClass]) + ", not TrueColor or DirectColor";
    if (h[kByteOrder] > 1) return "XWD: byte order " + std::to_string(h[kByteOrder]);
    uint64_t w = h[kPixmapWidth], ht = h[kPixmapHeight], bpl = h[kBytesPerLine];
    if (w == 0 || ht == 0 || w > 65536 || ht > 65536 || bpl < w * (bpp / 8)) return "XWD: bad size";
    uint64_t pixels = uint64_t(h[kHeaderSize]) + 12ull * h[kNColors]; // the name, then the colours (12 bytes each)
    if (pixels + bpl * ht > data.size())
        return "XWD: " + std::to_string(data.size()) + " bytes, " + std::to_string(pixels + bpl * ht) + " expected";
    uint32_t masks[3] = {h[kRedMask], h[kGreenMask], h[kBlueMask]};
    int shift[3], bits[3];
    for (int c = 0; c < 3; c++) {
        if (masks[c] == 0) return "XWD: a channel mask is 0";
        shift[c] = __builtin_ctz(masks[c]);
        bits[c] = __builtin_popcount(masks[c]);
    }
    bool msb = h[kByteOrder] == 1;
    size_t bytes = bpp / 8;
    out.width = int(w), out.height = int(ht);
    out.rgb.assign(3 * w * ht, 0);
    for (uint64_t y = 0; y < ht; y++)
        for (uint64_t x = 0; x < w; x++) {
            size_t at = size_t(pixels + y * bpl + x * bytes);
            uint32_t p = 0;
            for (size_t b = 0; b < bytes; b++) p |= u8(at + b) << (8 * (msb ? bytes - 1 - b : b));
            for (int c = 0; c < 3; c++) {
                uint32_t v = (p & masks[c]) >> shift[c], top = (bits[c] >= 32 ? ~0u : (1u << bits[c]) - 1);
                out.rgb[3 * (y * w + x) + c] = uint8_t(bits[c] == 8 ? v : (uint64_t(v) * 255 + top / 2) / top);
            }
        }
    return "";
}

// A private Xvfb server for one test; the destructor stops it.
class Xvfb {
  public:
    Xvfb(int width, int height) {
        char tmpl[] = "/tmp/isf-xvfb-XXXXXX";
        if (!::mkdtemp(tmpl)) {
            error_ = std::string("mkdtemp: ") + std::strerror(errno);
            return;
        }
        dir_ = tmpl;
        std::string xvfb = find_program("Xvfb");
        if (xvfb.empty()) {
            error_ = display_tools_missing();
            return;
        }
        std::string screen = std::to_string(width) + "x" + std::to_string(height) + "x24";
        for (int n = 90; n <= 190; n++) {
            std::string sock = "/tmp/.X11-unix/X" + std::to_string(n), lock = "/tmp/.X" + std::to_string(n) + "-lock";
            if (exists(sock) || exists(lock)) continue;
            std::string log = dir_ + "/xvfb.log";
            pid_ = spawn({xvfb, ":" + std::to_string(n), "-screen", "0", screen, "-nolisten", "tcp"}, "", log, log);
            if (pid_ <= 0) {
                error_ = "cannot start " + xvfb + ": " + std::strerror(errno);
                return;
            }
            // ready: the lock is ours and the socket is there; another server won the number: try the next
            auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
            bool exited = false;
            while (std::chrono::steady_clock::now() < end) {
                int status;
                if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                    exited = true;
                    break;
                }
                if (exists(sock) && lock_pid(lock) == pid_) {
                    display_ = ":" + std::to_string(n);
                    return;
                }
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
            }
            std::string said = read(log);
            if (exited) {
                pid_ = -1;
                if (said.find("already active") != std::string::npos || exists(lock)) continue;
                error_ = "Xvfb :" + std::to_string(n) + " exited at once:\n" + said;
                return;
            }
            stop();
            error_ = "Xvfb :" + std::to_string(n) + " did not open its socket " + sock + " within 10 s:\n" + said;
            return;
        }
        error_ = "no free X display number in 90..190";
    }
    ~Xvfb() {
        stop();
        if (!dir_.empty()) std::system(("rm -rf '" + dir_ + "'").c_str());
    }
    Xvfb(const Xvfb&) = delete;
    Xvfb& operator=(const Xvfb&) = delete;

    bool ok() const { return !display_.empty(); }
    const std::string& error() const { return error_; }
    const std::string& display() const { return display_; } // ":N"

    // Runs argv (argv[0] looked up in PATH) with DISPLAY set to this server, waits for it; its exit status
    // (-1: not started or killed by a signal), stdout and stderr.
    int run(const std::vector<std::string>& argv, std::string& out, std::string& err) const {
        std::string o = dir_ + "/run.out", e = dir_ + "/run.err";
        pid_t pid = spawn(argv, display_, o, e);
        if (pid <= 0) {
            out.clear();
            err = "cannot run " + argv[0] + ": " + std::strerror(errno);
            return -1;
        }
        int status = 0;
        while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
        }
        out = read(o), err = read(e);
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    }

    // A screenshot of the whole screen (xwd -root).  Returns "" or why not.
    std::string screenshot(Screenshot& s) const {
        if (!ok()) return "no server: " + error_;
        std::string out, err;
        int rc = run({"xwd", "-root", "-silent", "-display", display_}, out, err);
        if (rc != 0) return "xwd -root -silent -display " + display_ + ": status " + std::to_string(rc) + ": " + err;
        return parse_xwd(out, s);
    }

  private:
    std::string dir_, display_, error_;
    pid_t pid_ = -1;

    static bool exists(const std::string& path) {
        struct stat st;
        return ::lstat(path.c_str(), &st) == 0;
    }
    static std::string read(const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }
    // The process id in an X server's lock file ("%10d\n"), or -1.
    static pid_t lock_pid(const std::string& lock) {
        std::string s = read(lock);
        char* end = nullptr;
        long v = std::strtol(s.c_str(), &end, 10);
        return end && end != s.c_str() ? pid_t(v) : -1;
    }
    // Starts argv (argv[0] looked up in PATH) with stdin from /dev/null, stdout and stderr to files (the same
    // file twice: one log), and DISPLAY set when display is not empty.  The child gets SIGTERM when this
    // thread ends, so that a test that crashes (or that a sanitizer aborts) leaves no server behind.
    // Returns the child's pid, or -1 (errno set).
    static pid_t spawn(const std::vector<std::string>& argv, const std::string& display, const std::string& out,
                       const std::string& err) {
        std::string path = argv[0].find('/') == std::string::npos ? find_program(argv[0]) : argv[0];
        if (path.empty()) {
            errno = ENOENT;
            return -1;
        }
        std::vector<std::string> env;
        for (char** e = environ; *e; e++)
            if (display.empty() || std::strncmp(*e, "DISPLAY=", 8) != 0) env.push_back(*e);
        if (!display.empty()) env.push_back("DISPLAY=" + display);
        std::vector<char*> av, ev;
        for (auto& a : argv) av.push_back(const_cast<char*>(a.c_str()));
        av.push_back(nullptr);
        for (auto& e : env) ev.push_back(const_cast<char*>(e.c_str()));
        ev.push_back(nullptr);
        pid_t parent = ::getpid();
        pid_t pid = ::fork();
        if (pid != 0) return pid; // the parent (-1: fork failed)
        // the child: async-signal-safe calls only
        ::prctl(PR_SET_PDEATHSIG, SIGTERM);
        if (::getppid() != parent) ::_exit(127);
        int in = ::open("/dev/null", O_RDONLY), o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int e = err == out ? o : ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (in < 0 || o < 0 || e < 0) ::_exit(127);
        ::dup2(in, 0), ::dup2(o, 1), ::dup2(e, 2);
        ::close_range(3, ~0u, 0); // nothing else of the test's (its pipes, a window's X connection)
        ::execve(path.c_str(), av.data(), ev.data());
        const char msg[] = "xvfb.hpp: exec failed\n";
        (void)!::write(2, msg, sizeof msg - 1);
        ::_exit(127);
    }
    void stop() {
        if (pid_ <= 0) return;
        ::kill(pid_, SIGTERM);
        auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
        int status;
        while (::waitpid(pid_, &status, WNOHANG) != pid_) {
            if (std::chrono::steady_clock::now() >= end) {
                ::kill(pid_, SIGKILL);
                ::waitpid(pid_, &status, 0);
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        pid_ = -1;
    }
};

} // namespace isf::test
