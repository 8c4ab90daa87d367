// The preview window (compiler/driver/window.hpp) under a private Xvfb: an image shown appears on the
// screen pixel for pixel as the documented 8-bit conversion, a new size resizes the window, the title
// changes, a drag, the wheel and keys (sent through XTest by xdotool) come back as WindowEvents, and no
// display is a clear error.  Presentation is asynchronous: the waits below are deadlines that turn a hang
// into a failure, not timings.  Xvfb, xwd and xdotool come from scripts/setup.sh; without them these
// tests fail, unless ISF_NO_DISPLAY_TESTS=1 skips them.
#include <catch2/catch.hpp>

#include "window.hpp"
#include "xvfb.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <thread>
#include <vector>

using isf::cli::Window;
using isf::cli::WindowEvents;
using isf::test::Screenshot;
using isf::test::Xvfb;

namespace {

// Whether the display tests run here: false (with a warning) when ISF_NO_DISPLAY_TESTS=1; a failure
// when what they need is missing.
bool display_tests_run() {
    if (isf::test::display_tests_disabled()) {
        WARN("ISF_NO_DISPLAY_TESTS=1: the preview window is not tested");
        return false;
    }
    std::string why = isf::test::display_tools_missing();
    if (!why.empty()) FAIL(why);
    if (!isf::cli::window_supported())
        FAIL("isfc was built without SDL2 (package libsdl2-dev): run scripts/setup.sh and configure again "
             "(or set ISF_NO_DISPLAY_TESTS=1 to skip the tests that need a display)");
    return true;
}

// Sets (or, with null, unsets) an environment variable for a scope.
class SetEnv {
  public:
    SetEnv(const char* name, const char* value) : name_(name) {
        if (const char* old = std::getenv(name)) old_ = old;
        if (value) ::setenv(name, value, 1);
        else ::unsetenv(name);
    }
    ~SetEnv() {
        if (old_) ::setenv(name_.c_str(), old_->c_str(), 1);
        else ::unsetenv(name_.c_str());
    }
    SetEnv(const SetEnv&) = delete;
    SetEnv& operator=(const SetEnv&) = delete;

  private:
    std::string name_;
    std::optional<std::string> old_;
};

// The environment SDL reads at SDL_Init: this X display, no other way to a screen, and no D-Bus session
// bus.  (SDL_Init connects to the session bus; with none named, libdbus would "autolaunch" one for the
// display by running dbus-launch, a daemon that outlives the test, and where dbus-launch is not
// installed libdbus 1.14 leaks the buffer of its error message: LeakSanitizer fails the test.)
struct OnDisplay {
    SetEnv display, wayland, driver, bus;
    explicit OnDisplay(const std::string& d)
        : display("DISPLAY", d.c_str()), wayland("WAYLAND_DISPLAY", nullptr), driver("SDL_VIDEODRIVER", nullptr),
          bus("DBUS_SESSION_BUS_ADDRESS", "unix:path=/nonexistent/isf-window-test-no-session-bus") {}
};

// Waits until done() holds (polling every 10 ms), for at most seconds.
template <class F> bool wait_for(F done, double seconds = 5) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return done();
}

// The documented conversion of a linear value to 8 bits.
uint8_t to8(float v) {
    if (std::isnan(v) || v <= 0) return 0;
    if (v >= 1) return 255;
    return uint8_t(std::lround(255 * v));
}

// A w x h test image (3 floats a pixel): gradients in red and green, a pattern in blue, and on row 0 the
// values the conversion treats specially.  flip mirrors it, to tell two images apart.
std::vector<float> test_image(int w, int h, bool flip = false) {
    std::vector<float> px(3 * size_t(w) * h);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int xx = flip ? w - 1 - x : x;
            float* p = &px[3 * (size_t(y) * w + x)];
            p[0] = float(xx) / float(w - 1);
            p[1] = float(y) / float(h - 1);
            p[2] = float((xx * 7 + y * 3) % 17) / 16.0f;
        }
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const float special[] = {0, 1, 0.5f, nan, 2, -1, inf, -inf, 0.5f / 255, 1.5f / 255, 254.5f / 255,
                             1e-9f, 0.999f, -0.0f, 0.25f, 0.75f, 1.0f / 255, 254.0f / 255};
    int n = int(sizeof special / sizeof special[0]);
    for (int i = 0; i < n && i < w; i++)
        for (int c = 0; c < 3; c++) px[3 * size_t(i) + c] = special[(i + c * 5) % n];
    return px;
}

// What the screen shows at (0, 0) .. (w, h) differs from the conversion of rgb: "" when it does not,
// else the number of pixels that differ and the first of them.
std::string differences(const Screenshot& s, const std::vector<float>& rgb, int w, int h) {
    if (s.width < w || s.height < h)
        return "the screen is " + std::to_string(s.width) + "x" + std::to_string(s.height) + ", smaller than the image";
    long bad = 0;
    std::string first;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const uint8_t* got = s.at(x, y);
            const float* v = &rgb[3 * (size_t(y) * w + x)];
            if (got[0] == to8(v[0]) && got[1] == to8(v[1]) && got[2] == to8(v[2])) continue;
            if (bad++ == 0)
                first = "at (" + std::to_string(x) + ", " + std::to_string(y) + ") " + std::to_string(got[0]) + " " +
                        std::to_string(got[1]) + " " + std::to_string(got[2]) + " instead of " +
                        std::to_string(to8(v[0])) + " " + std::to_string(to8(v[1])) + " " + std::to_string(to8(v[2]));
        }
    return bad ? std::to_string(bad) + " pixels differ, the first " + first : "";
}

// Shows rgb and waits (up to 5 s) until the screen shows it exactly; "" or what the screen shows instead.
std::string show_and_check(const Xvfb& x, Window& win, const std::vector<float>& rgb, int w, int h) {
    uint64_t n = win.frames() + 1;
    win.show(rgb.data(), w, h);
    if (!wait_for([&] { return win.frames() >= n; })) return "frame " + std::to_string(n) + " never presented";
    std::string diff = "no screenshot";
    wait_for([&] {
        Screenshot s;
        diff = x.screenshot(s);
        if (diff.empty()) diff = differences(s, rgb, w, h);
        return diff.empty();
    });
    return diff;
}

// The line of `xwininfo -root -tree` that names the window titled title ("" when none does).
std::string window_line(const Xvfb& x, const std::string& title) {
    std::string out, err;
    if (x.run({"xwininfo", "-root", "-tree"}, out, err) != 0) return "";
    size_t at = out.find("\"" + title + "\"");
    if (at == std::string::npos) return "";
    size_t begin = out.rfind('\n', at), end = out.find('\n', at);
    begin = begin == std::string::npos ? 0 : begin + 1;
    return out.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
}

// Sends input with xdotool, then gathers the window's events until done(total) holds (up to `seconds`).
template <class F>
WindowEvents input(const Xvfb& x, Window& win, const std::vector<std::string>& args, F done, double seconds = 5) {
    std::vector<std::string> argv{"xdotool"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out, err;
    int rc = x.run(argv, out, err);
    INFO("xdotool " << args.front() << " ...: " << err);
    REQUIRE(rc == 0);
    WindowEvents total;
    wait_for([&] {
        win.wait(10);
        WindowEvents e = win.take();
        total.orbit_dx += e.orbit_dx, total.orbit_dy += e.orbit_dy, total.zoom += e.zoom;
        if (e.aov >= 0) total.aov = e.aov;
        total.quit = total.quit || e.quit;
        return done(total);
    }, seconds);
    return total;
}

} // namespace

// The reference the screen is compared with, on the values the conversion treats specially.
TEST_CASE("window: the conversion of linear values to 8 bits", "[cli][window]") {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    CHECK(to8(0) == 0);
    CHECK(to8(-0.0f) == 0);
    CHECK(to8(-1) == 0);
    CHECK(to8(nan) == 0);
    CHECK(to8(-inf) == 0);
    CHECK(to8(1) == 255);
    CHECK(to8(2) == 255);
    CHECK(to8(inf) == 255);
    CHECK(to8(0.5f) == 128); // 127.5 rounds away from zero
    CHECK(to8(1e-9f) == 0);
    CHECK(to8(1.0f / 255) == 1);
    CHECK(to8(0.999f) == 255);
}

TEST_CASE("window: an image shown appears on the screen pixel for pixel", "[cli][window]") {
    if (!display_tests_run()) return;
    const int w = 96, h = 64;
    Xvfb x(w, h);
    INFO(x.error());
    REQUIRE(x.ok());
    OnDisplay env(x.display());
    std::string why;
    auto win = Window::open(w, h, "isf window test", why);
    INFO("open: " << why);
    REQUIRE(win);
    CHECK(win->frames() == 0);
    // one window a process
    std::string why2;
    CHECK(!Window::open(w, h, "a second", why2));
    CHECK(why2.find("already open") != std::string::npos);

    std::vector<float> img = test_image(w, h);
    CHECK(show_and_check(x, *win, img, w, h) == "");
    CHECK(win->frames() == 1);
    // a second image of the same size replaces it
    std::vector<float> img2 = test_image(w, h, true);
    CHECK(show_and_check(x, *win, img2, w, h) == "");
    CHECK(win->frames() == 2);
    CHECK(!win->take().any());
}

TEST_CASE("window: an image of another size resizes the window", "[cli][window]") {
    if (!display_tests_run()) return;
    Xvfb x(160, 120);
    INFO(x.error());
    REQUIRE(x.ok());
    OnDisplay env(x.display());
    std::string why;
    auto win = Window::open(64, 48, "isf window resize", why);
    INFO("open: " << why);
    REQUIRE(win);
    bool xwininfo = !isf::test::find_program("xwininfo").empty();
    const int sizes[][2] = {{64, 48}, {120, 90}, {40, 30}, {160, 120}};
    for (auto& sz : sizes) {
        int w = sz[0], h = sz[1];
        INFO("image " << w << "x" << h);
        std::vector<float> img = test_image(w, h, w % 2 == 1);
        CHECK(show_and_check(x, *win, img, w, h) == "");
        if (xwininfo) {
            // the window's geometry: that size, at the top left corner of the screen
            std::string line = window_line(x, "isf window resize");
            INFO("xwininfo: " << line);
            CHECK(line.find(std::to_string(w) + "x" + std::to_string(h) + "+0+0") != std::string::npos);
        }
    }
}

TEST_CASE("window: set_title changes the window's title", "[cli][window]") {
    if (!display_tests_run()) return;
    if (isf::test::find_program("xwininfo").empty()) {
        WARN("xwininfo (package x11-utils) is not installed: the window's title is not checked");
        return;
    }
    Xvfb x(96, 64);
    INFO(x.error());
    REQUIRE(x.ok());
    OnDisplay env(x.display());
    std::string why;
    auto win = Window::open(96, 64, "isf title one", why);
    INFO("open: " << why);
    REQUIRE(win);
    CHECK(wait_for([&] { return window_line(x, "isf title one") != ""; }));
    win->set_title("isf title two: 42%");
    CHECK(wait_for([&] { return window_line(x, "isf title two: 42%") != ""; }));
    CHECK(window_line(x, "isf title one") == "");
}

TEST_CASE("window: a drag, the wheel and keys come back as events", "[cli][window]") {
    if (!display_tests_run()) return;
    if (isf::test::find_program("xdotool").empty())
        FAIL("xdotool is not installed (package xdotool): run scripts/setup.sh "
             "(or set ISF_NO_DISPLAY_TESTS=1 to skip the tests that need a display)");
    Xvfb x(96, 64);
    INFO(x.error());
    REQUIRE(x.ok());
    OnDisplay env(x.display());
    std::string why;
    auto win = Window::open(96, 64, "isf window events", why);
    INFO("open: " << why);
    REQUIRE(win);
    std::vector<float> img = test_image(96, 64);
    win->show(img.data(), 96, 64);
    REQUIRE(wait_for([&] { return win->frames() >= 1; }));
    CHECK(!win->wait(50)); // nothing yet
    CHECK(!win->take().any());

    // the pointer into the window: a move without a button is no orbit
    WindowEvents e = input(x, *win, {"mousemove", "10", "10"}, [](const WindowEvents&) { return false; }, 0.3);
    CHECK(!e.any());
    // a left-button drag by (20, 15)
    e = input(x, *win, {"mousedown", "1", "mousemove", "30", "25", "mouseup", "1"},
              [](const WindowEvents& t) { return t.orbit_dx == 20 && t.orbit_dy == 15; });
    CHECK(e.orbit_dx == 20);
    CHECK(e.orbit_dy == 15);
    CHECK(e.zoom == 0);
    CHECK(e.aov == -1);
    CHECK(!e.quit);
    // the wheel: three steps up (towards), then two down (away)
    e = input(x, *win, {"click", "--repeat", "3", "--delay", "1", "4"},
              [](const WindowEvents& t) { return t.zoom == 3; });
    CHECK(e.zoom == 3);
    CHECK(e.orbit_dx == 0);
    e = input(x, *win, {"click", "--repeat", "2", "--delay", "1", "5"},
              [](const WindowEvents& t) { return t.zoom == -2; });
    CHECK(e.zoom == -2);
    // the AOV keys, each by number and by letter; the last one pressed counts
    const std::pair<const char*, int> keys[] = {{"2", 1}, {"3", 2}, {"4", 3}, {"1", 0},
                                                {"d", 1}, {"n", 2}, {"v", 3}, {"s", 0}};
    for (auto [key, aov] : keys) {
        INFO("key " << key);
        e = input(x, *win, {"key", key}, [&](const WindowEvents& t) { return t.aov == aov; });
        CHECK(e.aov == aov);
        CHECK(!e.quit);
    }
    e = input(x, *win, {"key", "1", "key", "3"}, [](const WindowEvents& t) { return t.aov == 2; });
    CHECK(e.aov == 2);
    // q and Escape: quit
    e = input(x, *win, {"key", "q"}, [](const WindowEvents& t) { return t.quit; });
    CHECK(e.quit);
    e = input(x, *win, {"key", "Escape"}, [](const WindowEvents& t) { return t.quit; });
    CHECK(e.quit);
    CHECK(e.aov == -1);
    // another key is nothing
    e = input(x, *win, {"key", "x"}, [](const WindowEvents&) { return false; }, 0.3);
    CHECK(!e.any());
}

TEST_CASE("window: no display is a clear error", "[cli][window]") {
    SetEnv display("DISPLAY", nullptr), wayland("WAYLAND_DISPLAY", nullptr), driver("SDL_VIDEODRIVER", nullptr);
    std::string why;
    auto t0 = std::chrono::steady_clock::now();
    auto win = Window::open(96, 64, "isf no display", why);
    double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    CHECK(!win);
    if (isf::cli::window_supported()) CHECK(why == "no display (DISPLAY is not set)");
    else CHECK(why == "isfc was built without SDL2");
    CHECK(s < 1);
    // a size no window can have
    if (isf::cli::window_supported()) {
        SetEnv display2("DISPLAY", ":1");
        CHECK(!Window::open(0, 64, "isf bad size", why));
        CHECK(why.find("size") != std::string::npos);
    }
}
