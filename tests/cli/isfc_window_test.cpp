// isfc preview --window under a private X server (tests/xvfb.hpp): a screenshot of the window, once
// the render is complete, is the image `isfc render` writes for the same view, pixel for pixel; a
// key shows another buffer, the wheel zooms and a drag orbits (each restarting the render), and q
// ends it with status 0.  xdotool sends the input.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"
#include "xvfb.hpp"

#include "image_io.hpp"

#include <chrono>
#include <cmath>
#include <thread>

namespace {

bool display_tests_here() {
    if (isf::test::display_tests_disabled()) {
        WARN("ISF_NO_DISPLAY_TESTS=1: the window is not tested");
        return false;
    }
    std::string missing = isf::test::display_tools_missing();
    if (!missing.empty()) FAIL(missing);
    if (isf::test::find_program("xdotool").empty()) FAIL("xdotool is not installed: run scripts/setup.sh");
    return true;
}

// The window's pixels: the top-left w x h of the screen.
std::vector<uint8_t> window_pixels(const isf::test::Xvfb& x, int w, int h) {
    isf::test::Screenshot s;
    std::string e = x.screenshot(s);
    if (!e.empty() || s.width < w || s.height < h) return {};
    std::vector<uint8_t> px(3 * size_t(w) * h);
    for (int y = 0; y < h; y++)
        for (int i = 0; i < 3 * w; i++) px[3 * size_t(y) * w + i] = s.rgb[3 * (size_t(y) * s.width) + i];
    return px;
}

long lit(const std::vector<uint8_t>& px) {
    long n = 0;
    for (size_t i = 0; i + 2 < px.size(); i += 3) n += px[i] + px[i + 1] + px[i + 2] > 0;
    return n;
}

template <class F> bool wait_for(F done, double seconds = 60) {
    auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
        if (done()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return done();
}

size_t count(const std::string& s, const std::string& part) {
    size_t n = 0;
    for (size_t at = s.find(part); at != std::string::npos; at = s.find(part, at + 1)) n++;
    return n;
}

} // namespace

TEST_CASE("isfc preview --window: the window shows the render; keys, wheel and drag", "[cli][window]") {
    if (!display_tests_here()) return;
    const int W = 96, H = 64;
    isf::test::Xvfb x(W + 32, H + 32); // the window at the top left, the rest of the screen black
    REQUIRE(x.error() == "");
    std::string d = fresh_dir("window");
    std::ofstream(d + "/scene.isf") << isf::test::read_text(kSphere);
    // the same view, rendered
    Run r = isfc_in({"render", "scene.isf", "--width", std::to_string(W), "--height", std::to_string(H), "-o", "render.png", "-q"}, d);
    REQUIRE(r.status == 0);
    int rw, rh, rc;
    std::vector<float> ref;
    REQUIRE(isf::read_image(d + "/render.png", rw, rh, rc, ref) == "");
    std::vector<uint8_t> expect(ref.size());
    for (size_t i = 0; i < ref.size(); i++) expect[i] = uint8_t(std::lround(ref[i] * 255)); // (8-bit PNG: exact)

    // (no session bus: SDL would ask libdbus to start one for the display, and with no dbus-launch
    // installed libdbus leaks the error message, which LeakSanitizer reports; tests/cli/window_test.cpp)
    std::string cmd = "cd " + quote(d) + " && (DISPLAY=" + x.display() +
                      " DBUS_SESSION_BUS_ADDRESS=unix:path=/nonexistent/isf-window-test-no-session-bus timeout -s INT 120 " + quote(ISFC_PATH) +
                      " preview scene.isf --window --width " + std::to_string(W) + " --height " + std::to_string(H) +
                      " --refresh 20 > out 2> err; echo $? > rc) > /dev/null 2>&1 &";
    REQUIRE(std::system(("bash -c " + quote(cmd)).c_str()) == 0);
    auto err = [&] { return exists(d + "/err") ? isf::test::read_text(d + "/err") : std::string(); };
    REQUIRE(wait_for([&] { return has(err(), "isfc: preview: done"); }));
    CHECK(has(err(), "isfc: preview: loaded scene.isf; first frame"));
    // the final frame on the screen is the render (the window thread presents it within a few ms)
    std::vector<uint8_t> shown;
    bool same = wait_for([&] { return (shown = window_pixels(x, W, H)) == expect; }, 10);
    if (!same && shown.size() == expect.size()) {
        size_t diff = 0;
        for (size_t i = 0; i < shown.size(); i++) diff += shown[i] != expect[i];
        INFO(diff << " of " << shown.size() << " channel values differ");
        CHECK(same);
    }
    REQUIRE(same);
    long lit0 = lit(shown);
    CHECK(lit0 > 100);

    auto xdo = [&](const std::vector<std::string>& args) {
        std::vector<std::string> argv{"xdotool"};
        argv.insert(argv.end(), args.begin(), args.end());
        std::string o, e;
        int st = x.run(argv, o, e);
        INFO("xdotool: " << e);
        CHECK(st == 0);
    };
    // key 2: the depth buffer, grey
    xdo({"mousemove", std::to_string(W / 2), std::to_string(H / 2)});
    xdo({"key", "2"});
    CHECK(wait_for([&] {
        std::vector<uint8_t> px = window_pixels(x, W, H);
        bool grey = !px.empty();
        for (size_t i = 0; i + 2 < px.size(); i += 3) grey = grey && px[i] == px[i + 1] && px[i] == px[i + 2];
        return grey && px != expect && lit(px) > 100;
    }, 10));
    xdo({"key", "1"}); // back to the shaded image
    CHECK(wait_for([&] { return window_pixels(x, W, H) == expect; }, 10));
    // the wheel, three steps towards: a bigger sphere, rendered again to completion
    xdo({"click", "--repeat", "3", "4"}); // button 4: wheel up
    REQUIRE(wait_for([&] { return count(err(), "isfc: preview: done") >= 2; }));
    long lit1 = 0;
    CHECK(wait_for([&] { return (lit1 = lit(window_pixels(x, W, H))) > lit0 * 1.2; }, 10));
    // a drag to the right: the camera orbits (the sphere looks the same from anywhere, the light does not)
    std::vector<uint8_t> before = window_pixels(x, W, H);
    xdo({"mousemove", "20", std::to_string(H / 2), "mousedown", "1", "mousemove", "70", std::to_string(H / 2), "mouseup", "1"});
    REQUIRE(wait_for([&] { return count(err(), "isfc: preview: done") >= 3; }));
    CHECK(wait_for([&] {
        std::vector<uint8_t> px = window_pixels(x, W, H);
        return !px.empty() && px != before && std::abs(lit(px) - lit1) < lit1 / 10;
    }, 10));
    // q ends it: status 0
    xdo({"key", "q"});
    REQUIRE(wait_for([&] { return exists(d + "/rc") && !isf::test::read_text(d + "/rc").empty(); }));
    CHECK(isf::test::read_text(d + "/rc") == "0\n");
    INFO("stderr: " << err());
    CHECK(!has(err(), "error"));
}

TEST_CASE("isfc preview --window: no display is a clear error", "[cli][window]") {
    Run r = isfc({"preview", kSphere, "--window"});
    CHECK(r.status == 1);
    CHECK(has(r.err, "isfc: error: cannot open a window: "));
    CHECK(has(r.err, "DISPLAY"));
}
