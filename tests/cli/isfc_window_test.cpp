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

} // namespace

TEST_CASE("isfc preview --window: the window shows the render, and keys, the wheel and a drag act on it", "[cli][window]") {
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
    // Until the render an interaction started is complete and on the screen: isfc has said "done"
    // last and the window has shown the same pixels for 200 ms (one interaction may restart the
    // render several times, as its events arrive).
    auto settle = [&] {
        std::vector<uint8_t> prev;
        int same = 0;
        return wait_for([&] {
            std::string e = err();
            size_t last = e.rfind("isfc: preview: ");
            bool done = last != std::string::npos && last == e.rfind("isfc: preview: done");
            std::vector<uint8_t> px = window_pixels(x, W, H);
            same = done && !px.empty() && px == prev ? same + 1 : 0;
            prev = px;
            return same >= 4;
        }, 30) ? prev : std::vector<uint8_t>{};
    };
    // the wheel, three steps towards: a bigger sphere
    size_t dones = count(err(), "isfc: preview: done");
    xdo({"click", "--repeat", "3", "4"}); // button 4: wheel up
    REQUIRE(wait_for([&] { return count(err(), "isfc: preview: done") > dones; }));
    std::vector<uint8_t> zoomed = settle();
    long lit1 = lit(zoomed);
    CHECK(lit1 > lit0 * 1.2);
    // a drag to the right: the camera orbits (the sphere looks the same from anywhere, the light does not)
    dones = count(err(), "isfc: preview: done");
    xdo({"mousemove", "20", std::to_string(H / 2), "mousedown", "1", "mousemove", "70", std::to_string(H / 2), "mouseup", "1"});
    REQUIRE(wait_for([&] { return count(err(), "isfc: preview: done") > dones; }));
    std::vector<uint8_t> orbited = settle();
    CHECK(!orbited.empty());
    CHECK(orbited != zoomed);
    CHECK(std::abs(lit(orbited) - lit1) < lit1 / 10);
    // an edit of the file (its camera unchanged) reloads it and keeps the camera where the drag left it
    dones = count(err(), "isfc: preview: done");
    std::ofstream(d + "/scene.isf", std::ios::app) << "// an edit\n";
    REQUIRE(wait_for([&] { return has(err(), "isfc: preview: reloaded scene.isf") && count(err(), "isfc: preview: done") > dones; }));
    CHECK(settle() == orbited);
    // q ends it: status 0
    xdo({"key", "q"});
    REQUIRE(wait_for([&] { return exists(d + "/rc") && !isf::test::read_text(d + "/rc").empty(); }));
    INFO("stderr: " << err() << "\nstdout: " << isf::test::read_text(d + "/out"));
    CHECK(isf::test::read_text(d + "/rc") == "0\n");
    CHECK(!has(err(), "error"));
}

TEST_CASE("isfc preview --window: no display is a clear error", "[cli][window]") {
    Run r = isfc({"preview", kSphere, "--window"});
    CHECK(r.status == 1);
    CHECK(has(r.err, "isfc: error: cannot open a window: "));
    CHECK(has(r.err, "DISPLAY"));
}

TEST_CASE("isfc repl --window: the live view in the window, and a drag that :save keeps", "[cli][window][repl]") {
    if (!display_tests_here()) return;
    if (std::system("command -v tmux > /dev/null") != 0) FAIL("tmux is not installed: run scripts/setup.sh");
    const int W = 96, H = 64;
    isf::test::Xvfb x(W + 32, H + 32);
    REQUIRE(x.error() == "");
    std::string d = fresh_dir("repl-window");
    std::string tmux = "tmux -L isf-win-" + std::to_string(getpid()) + " -f /dev/null";
    struct Kill {
        std::string tmux;
        ~Kill() { std::system((tmux + " kill-server > /dev/null 2>&1").c_str()); }
    } kill{tmux};
    std::string cmd = "cd " + quote(d) + " && env DISPLAY=" + x.display() +
                      " DBUS_SESSION_BUS_ADDRESS=unix:path=/nonexistent/isf-window-test-no-session-bus HOME=" + quote(d) + " " +
                      quote(ISFC_PATH) + " repl --window --refresh 20; echo EXIT=$? > status";
    REQUIRE(std::system((tmux + " new-session -d -x 100 -y 30 " + quote(cmd)).c_str()) == 0);
    auto screen = [&] {
        std::system((tmux + " capture-pane -p > " + quote(d + "/screen")).c_str());
        return isf::test::read_text(d + "/screen");
    };
    auto line = [&](const std::string& text) {
        std::string t = text;
        if (!t.empty() && t.back() == ';') t = t.substr(0, t.size() - 1) + "\\;";
        std::system((tmux + " send-keys -l " + quote(t) + " && " + tmux + " send-keys Enter").c_str());
    };
    REQUIRE(wait_for([&] { return has(screen(), "isf>"); }));
    line(":size " + std::to_string(W) + " " + std::to_string(H));
    line("surface = sphere(p, 1);");
    REQUIRE(wait_for([&] { return has(screen(), "defined surface; compiled in"); }));
    line(":render r.png");
    REQUIRE(wait_for([&] { return has(screen(), "wrote r.png"); }));
    int rw, rh, rc;
    std::vector<float> ref;
    REQUIRE(isf::read_image(d + "/r.png", rw, rh, rc, ref) == "");
    std::vector<uint8_t> expect(ref.size());
    for (size_t i = 0; i < ref.size(); i++) expect[i] = uint8_t(std::lround(ref[i] * 255));
    // the live view, once complete, is the :render image
    CHECK(wait_for([&] { return window_pixels(x, W, H) == expect; }, 30));
    // its title: the statistics
    std::string o, e;
    CHECK(x.run({"xdotool", "search", "--name", "isfc repl: shade, .* iterations, top <f> .* done"}, o, e) == 0);
    // a drag orbits the camera: the session's camera block follows
    CHECK(x.run({"xdotool", "mousemove", "20", std::to_string(H / 2), "mousedown", "1", "mousemove", "60", std::to_string(H / 2),
                 "mouseup", "1"}, o, e) == 0);
    CHECK(wait_for([&] {
        std::vector<uint8_t> px = window_pixels(x, W, H);
        return !px.empty() && px != expect;
    }, 10));
    line(":save s.isf");
    REQUIRE(wait_for([&] { return has(screen(), "saved s.isf"); }));
    std::string saved = isf::test::read_text(d + "/s.isf");
    INFO("saved: " << saved);
    CHECK(has(saved, "camera {"));
    CHECK(!has(saved, "eye = [0, 0, -4];"));
    // q closes the window; the REPL goes on
    CHECK(x.run({"xdotool", "mousemove", std::to_string(W / 2), std::to_string(H / 2), "key", "q"}, o, e) == 0);
    CHECK(wait_for([&] { return has(screen(), "(the preview window is closed; :quit leaves the REPL)"); }, 10));
    bool gone = wait_for([&] { return x.run({"xdotool", "search", "--name", "isfc repl"}, o, e) != 0; }, 10);
    if (!gone) {
        std::string tree, te;
        x.run({"xwininfo", "-root", "-tree"}, tree, te);
        INFO("windows: " << o << "\n" << tree);
        CHECK(gone);
    }
    line(":camera");
    CHECK(wait_for([&] { return has(screen(), "fov = 40;"); }));
    line(":quit");
    REQUIRE(wait_for([&] { return exists(d + "/status"); }, 30));
    CHECK(isf::test::read_text(d + "/status") == "EXIT=0\n");
}
