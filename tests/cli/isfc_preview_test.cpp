// isfc preview (watch mode): it renders the file into the preview image, picks up a change on disk,
// survives a broken edit (the errors printed, the last good image kept) followed by a fixed one, and
// ends cleanly on SIGINT, leaving no temporary file behind.  The waits below are deadlines that turn a
// hang into a failure, not timings.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include "image_io.hpp"

#include <chrono>
#include <thread>

namespace {

// The lit pixels of an 8-bit preview image.
long lit(const std::string& path) {
    int w, h, c;
    std::vector<float> px;
    REQUIRE(isf::read_image(path, w, h, c, px) == "");
    long n = 0;
    for (size_t i = 0; i < px.size(); i += c) n += px[i] + px[i + 1] + px[i + 2] > 0;
    return n;
}

} // namespace

TEST_CASE("isfc preview: renders, reloads on a change, survives a broken edit", "[cli][preview]") {
    std::string d = fresh_dir("preview");
    std::string sphere = isf::test::read_text(kSphere);
    std::ofstream(d + "/scene.isf") << sphere;
    std::string cmd = "cd " + quote(d) + " && (timeout -s INT 120 " + quote(ISFC_PATH) +
                      " preview scene.isf --preview-file view.png --width 64 --height 48 --refresh 50 > out 2> err;"
                      " echo $? > rc) > /dev/null 2>&1 & echo $! > " + quote(d + "/pid");
    REQUIRE(std::system(("bash -c " + quote(cmd)).c_str()) == 0);
    auto err = [&] { return exists(d + "/err") ? isf::test::read_text(d + "/err") : std::string(); };
    // the first render, to completion
    REQUIRE(wait_for([&] { return has(err(), "isfc: preview: done"); }));
    CHECK(has(err(), "isfc: preview: loaded scene.isf; first frame"));
    long before = lit(d + "/view.png");
    CHECK(before > 100);
    // a broken edit: the error with its caret, and the last good image stays
    std::ofstream(d + "/scene.isf") << "surface = length(p) - ;\n";
    REQUIRE(wait_for([&] { return has(err(), "has errors; keeping the last good surface"); }));
    CHECK(has(err(), "scene.isf:1:23: error: expected an expression"));
    CHECK(lit(d + "/view.png") == before);
    // a fixed edit: a smaller sphere, rendered to completion
    std::string smaller = sphere;
    size_t at = smaller.find("surface");
    REQUIRE(at != std::string::npos);
    smaller.insert(at, "let shrink = 0.5;\n");
    size_t eq = smaller.find(';', smaller.find("surface"));
    smaller.insert(eq, " + shrink");
    std::ofstream(d + "/scene.isf") << smaller;
    REQUIRE(wait_for([&] { return count(err(), "isfc: preview: done") >= 2; }));
    CHECK(has(err(), "isfc: preview: reloaded scene.isf; first frame"));
    long after = lit(d + "/view.png");
    INFO("lit pixels: " << before << " before, " << after << " after");
    CHECK(after < before);
    CHECK(after > 0);
    // SIGINT ends it with status 0; nothing left but its outputs
    std::string pid = isf::test::read_text(d + "/pid");
    while (!pid.empty() && pid.back() == '\n') pid.pop_back();
    // (to isfc itself: a background job's SIGINT is ignored by the shell and timeout in between)
    std::system(("pkill -INT -P \"$(pgrep -P " + pid + ")\" > /dev/null 2>&1").c_str());
    REQUIRE(wait_for([&] { return exists(d + "/rc") && !isf::test::read_text(d + "/rc").empty(); }));
    CHECK(isf::test::read_text(d + "/rc") == "0\n");
    CHECK(listing(d) == std::vector<std::string>{"err", "out", "pid", "rc", "scene.isf", "view.png"});
    CHECK(isf::test::read_text(d + "/out").empty());
}

TEST_CASE("isfc preview: wrong command lines", "[cli][preview]") {
    check_usage_error(isfc({"preview"}), "'preview' takes one FILE.isf");
    check_usage_error(isfc({"preview", kSphere}), "'preview' needs --preview-file FILE.png, --window or a terminal");
    check_usage_error(isfc({"preview", kSphere, "--terminal", "--refresh", "1"}), "'--refresh' needs a number from 10");
    check_usage_error(isfc({"preview", kSphere, "--terminal", "--samples", "2"}), "'preview' does not take the option '--samples'");
    Run r = isfc({"preview", kSphere, "--preview-file", kSphere});
    CHECK(r.status == 1);
    CHECK(has(r.err, "unknown image format '.isf'"));
}
