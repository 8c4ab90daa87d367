// isfc render: outputs (image, AOVs, statistics, snapshots), both methods, early stops, and bad
// command lines and paths: a clear message, a non-zero status, nothing half-written, the input never
// overwritten.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"
#include "image_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <dirent.h>
#include <sys/stat.h>

namespace {

// A PFM file's header and pixels.
struct Pfm {
    int channels = 0, w = 0, h = 0;
    std::vector<float> px;
};
Pfm read_pfm(const std::string& path) {
    std::string s = isf::test::read_text(path);
    Pfm p;
    REQUIRE(s.size() > 3);
    p.channels = s[1] == 'F' ? 3 : 1;
    size_t pos = 3;
    auto num = [&](char end) {
        size_t e = s.find(end, pos);
        std::string t = s.substr(pos, e - pos);
        pos = e + 1;
        return std::stod(t);
    };
    p.w = int(num(' '));
    p.h = int(num('\n'));
    double scale = num('\n');
    CHECK(scale < 0); // little-endian
    size_t n = size_t(p.w) * p.h * p.channels;
    REQUIRE(s.size() - pos == n * 4);
    p.px.resize(n);
    std::memcpy(p.px.data(), s.data() + pos, n * 4);
    return p;
}

// "key": value in the JSON text, as a string ("" when missing)
std::string json_value(const std::string& j, const std::string& key) {
    size_t k = j.find("\"" + key + "\":");
    if (k == std::string::npos) return "";
    size_t b = k + key.size() + 3;
    while (b < j.size() && j[b] == ' ') b++;
    size_t e = j.find_first_of(",\n}", b);
    return j.substr(b, e - b);
}

} // namespace

TEST_CASE("isfc render: the image, coverage and depth AOVs and statistics, both methods", "[cli][render]") {
    for (const char* method : {"progressive", "raycast"}) {
        std::string d = fresh_dir(std::string("out-") + method);
        Run r = isfc({"render", kSphere, "-o", d + "/s.png", "--aov", "coverage=" + d + "/c.pfm", "--aov",
                      "depth=" + d + "/d.pfm", "--stats", d + "/s.json", "--method", method, "--width", "160", "--height",
                      "120"});
        INFO(method << ": " << r.err);
        REQUIRE(r.status == 0);
        CHECK(r.out.empty());
        CHECK(has(r.err, "isfc: wrote " + d + "/s.png (160 x 120, " + method));
        // exactly these files: nothing temporary left behind
        CHECK(listing(d) == std::vector<std::string>{"c.pfm", "d.pfm", "s.json", "s.png"});
        Pfm c = read_pfm(d + "/c.pfm"), dp = read_pfm(d + "/d.pfm");
        CHECK(c.channels == 1);
        CHECK(c.w == 160);
        CHECK(c.h == 120);
        long covered = 0;
        bool depth_ok = true;
        for (size_t i = 0; i < c.px.size(); i++) {
            CHECK((c.px[i] == 0 || c.px[i] == 1));
            if (c.px[i] == 1) {
                covered++;
                depth_ok &= dp.px[i] > 2.9f && dp.px[i] < 4.0f; // the front of the unit sphere, seen from 4
            } else {
                depth_ok &= std::isinf(dp.px[i]);
            }
        }
        CHECK(depth_ok);
        // the unit sphere from 4 away at 40 degrees: a disc of radius 42.6 pixels, 29.7% of the image
        CHECK(covered > 0.28 * c.px.size());
        CHECK(covered < 0.32 * c.px.size());
        std::string j = isf::test::read_text(d + "/s.json");
        CHECK(json_value(j, "method") == std::string("\"") + method + "\"");
        CHECK(json_value(j, "width") == "160");
        CHECK(json_value(j, "height") == "120");
        CHECK(json_value(j, "done") == "true");
        for (const char* key : {"iterations", "seconds", "cells_pushed", "cells_discarded", "march_steps", "raa_evals",
                                "point_evals", "value_evals", "peak_queue", "peak_queue_bytes", "t_near", "t_far", "compile_ms"})
            CHECK(json_value(j, key) != "");
        if (std::string(method) == "raycast") CHECK(json_value(j, "iterations") == "19200");
    }
}

TEST_CASE("isfc render: AOVs in float and 8-bit formats, params, quiet", "[cli][render]") {
    std::string d = fresh_dir("aovs");
    std::string params = isf::test::source_path("examples/params.isf");
    Run r = isfc({"render", params, "-o", d + "/p.exr", "--aov", "normal=" + d + "/n.png", "--aov", "variance=" + d + "/v.tif",
                  "--aov", "depth=" + d + "/d.png", "--width", "64", "--height", "48", "--param", "radius=0.5", "-q"});
    INFO(r.err);
    CHECK(r.status == 0);
    CHECK(r.err.empty()); // quiet
    CHECK(listing(d) == std::vector<std::string>{"d.png", "n.png", "p.exr", "v.tif"});
    // a smaller radius covers less
    std::string d2 = fresh_dir("aovs2");
    Run a = isfc({"render", params, "-o", d2 + "/a.png", "--aov", "coverage=" + d2 + "/a.pfm", "--width", "64", "--height",
                  "48", "-q", "--param", "radius=0.5"});
    Run b = isfc({"render", params, "-o", d2 + "/b.png", "--aov", "coverage=" + d2 + "/b.pfm", "--width", "64", "--height",
                  "48", "-q"});
    REQUIRE(a.status == 0);
    REQUIRE(b.status == 0);
    auto count = [](const Pfm& p) {
        long n = 0;
        for (float v : p.px) n += v != 0;
        return n;
    };
    CHECK(count(read_pfm(d2 + "/a.pfm")) < count(read_pfm(d2 + "/b.pfm")) / 2);
}

TEST_CASE("isfc render: PNG through libpng, without the image module, quantised as OpenImageIO does", "[cli][render]") {
    std::string d = fresh_dir("png");
    std::string sphere = isf::test::source_path("examples/sphere.isf");
    // the same render as floats (PFM) and as PNG, with a 1-channel AOV; the dynamic loader says what it
    // loads: not OpenImageIO's module, for PNG and PFM alone
    std::string cmd = "LD_DEBUG=files timeout 60 env -u DISPLAY " + quote(ISFC_PATH) + " render " + quote(sphere) + " -o " +
                      quote(d + "/a.png") + " --aov " + quote("depth=" + d + "/d.png") + " --aov " +
                      quote("coverage=" + d + "/c.pfm") + " --width 64 --height 48 --threads 1 -q 2> " + quote(d + "/ld.txt");
    REQUIRE(std::system(("bash -c " + quote(cmd)).c_str()) == 0);
    std::string ld = isf::test::read_text(d + "/ld.txt");
    CHECK(ld.find("generating link map") != std::string::npos); // (LD_DEBUG works here)
    CHECK(ld.find("libisf_oiio.so") == std::string::npos);
    Run f = isfc({"render", sphere, "-o", d + "/a.pfm", "--width", "64", "--height", "48", "--threads", "1", "-q"});
    REQUIRE(f.status == 0);
    Pfm p = read_pfm(d + "/a.pfm");
    REQUIRE(p.channels == 3);
    int w = 0, h = 0, ch = 0;
    std::vector<float> png;
    REQUIRE(isf::read_image(d + "/a.png", w, h, ch, png) == "");
    REQUIRE(w == 64);
    REQUIRE(h == 48);
    REQUIRE(ch == 3);
    long wrong = 0, mid = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w * 3; x++) {
            float v = p.px[size_t(h - 1 - y) * w * 3 + x]; // (PFM: bottom row first)
            float s = v * 255.0f + 0.5f;
            int want = s >= 255.0f ? 255 : s > 0.0f ? int(s) : 0;
            int got = int(std::lround(png[size_t(y) * w * 3 + x] * 255.0f));
            wrong += got != want;
            mid += want > 0 && want < 255;
        }
    CHECK(wrong == 0);
    CHECK(mid > 1000); // (shaded values, not only background)
    std::vector<float> depth;
    REQUIRE(isf::read_image(d + "/d.png", w, h, ch, depth) == "");
    CHECK(ch == 1);
    CHECK(*std::max_element(depth.begin(), depth.end()) == 1.0f); // the nearest point, brightest
}

TEST_CASE("isfc render: early stops write the current estimate", "[cli][render]") {
    std::string d = fresh_dir("early");
    std::string gyroid = isf::test::source_path("examples/gyroid.isf");
    Run it = isfc({"render", gyroid, "-o", d + "/it.png", "--max-iterations", "2000", "--stats", d + "/it.json"});
    CHECK(it.status == 0);
    CHECK(has(it.err, "stopped early: the current estimate"));
    std::string j = isf::test::read_text(d + "/it.json");
    CHECK(json_value(j, "iterations") == "2000");
    CHECK(json_value(j, "done") == "false");
    Run tl = isfc({"render", gyroid, "-o", d + "/tl.png", "--time-limit", "0.05", "--width", "1600", "--height", "1200",
                   "--stats", d + "/tl.json"});
    CHECK(tl.status == 0);
    CHECK(has(tl.err, "stopped early"));
    CHECK(json_value(isf::test::read_text(d + "/tl.json"), "done") == "false");
    CHECK(exists(d + "/tl.png"));
}

TEST_CASE("isfc render: snapshots every N iterations and at listed iterations", "[cli][render]") {
    std::string d = fresh_dir("snaps");
    Run r = isfc({"render", kSphere, "-o", d + "/final.png", "--width", "200", "--height", "150", "--snapshots", d,
                  "--every", "2000", "--stats", d + "/s.json", "--variance-every", "500"});
    REQUIRE(r.status == 0);
    std::string j = isf::test::read_text(d + "/s.json");
    long iters = std::stol(json_value(j, "iterations"));
    auto files = listing(d);
    long snaps = 0;
    for (const std::string& f : files) snaps += f.rfind("snapshot_", 0) == 0;
    // one every 2000 iterations, and the final one
    CHECK(iters > 2000);
    CHECK(snaps == iters / 2000 + 1);
    CHECK(exists(d + "/snapshot_000002000.png"));
    CHECK(json_value(j, "variance_every") == "500");
    CHECK(j.find("\"variance_curve\": [") != std::string::npos);

    std::string d2 = fresh_dir("snaps-at");
    Run a = isfc({"render", kSphere, "-o", d2 + "/final.png", "--width", "200", "--height", "150", "--snapshots", d2, "--at",
                  "100,1000,3000"});
    REQUIRE(a.status == 0);
    for (const char* f : {"snapshot_000000100.png", "snapshot_000001000.png", "snapshot_000003000.png"}) CHECK(exists(d2 + "/" + f));

    // a missing snapshot directory is made; one whose parent is missing is an error, and nothing is written
    std::string d3 = fresh_dir("snaps-new");
    Run m = isfc({"render", kSphere, "-o", d3 + "/final.png", "--width", "64", "--height", "48", "--snapshots", d3 + "/series",
                  "--at", "100"});
    REQUIRE(m.status == 0);
    CHECK(exists(d3 + "/series/snapshot_000000100.png"));
    Run bad = isfc({"render", kSphere, "-o", d3 + "/final2.png", "--width", "64", "--height", "48", "--snapshots",
                    d3 + "/no/series", "--at", "100"});
    CHECK(bad.status == 1);
    CHECK(has(bad.err, "cannot make the snapshot directory"));
    CHECK(!exists(d3 + "/final2.png"));
    CHECK(!exists(d3 + "/no"));
}

TEST_CASE("isfc render: wrong command lines exit with 2", "[cli][render]") {
    std::string d = fresh_dir("usage");
    std::string out = d + "/x.png";
    check_usage_error(isfc({"render", kSphere}), "'render' needs -o FILE");
    check_usage_error(isfc({"render", "-o", out}), "'render' takes one FILE.isf");
    check_usage_error(isfc({"render", kSphere, "-o"}), "option '-o' needs an output path");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--method", "magic"}), "'--method' is progressive, raycast or reference");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--width", "0"}), "at least one pixel");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--width", "-5"}), "'--width' needs a whole number");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--width", "abc"}), "'--width' needs a whole number");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--height", "99999999999"}), "'--height' needs a whole number");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--time-limit", "-1"}), "'--time-limit' needs a number");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--aov", "albedo=" + d + "/a.png"}), "unknown AOV 'albedo'");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--aov", "depth"}), "'--aov' takes NAME=FILE");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--every", "10"}), "need '--snapshots DIR'");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--snapshots", d}), "'--snapshots' needs '--every N'");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--snapshots", d, "--at", "5,x"}), "'--at' takes positive");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--timings"}), "'render' does not take the option '--timings'");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--threads", "0"}), "'--threads' is 1 to 64");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--threads", "65"}), "'--threads' needs a whole number from 0 to 64");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--threads", "two"}), "'--threads' needs a whole number");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--lod", "-1"}), "'--lod' needs a number from 0 to");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--lod", "nan"}), "'--lod' needs a number from 0 to");
    check_usage_error(isfc({"render", kSphere, "-o", out, "--lod"}), "option '--lod' needs a number of pixel footprints");
    CHECK(listing(d).empty()); // nothing written
}

TEST_CASE("isfc render --threads: the same image on any number of threads, said in the statistics", "[cli][render][threads]") {
    std::string d = fresh_dir("threads");
    for (const char* method : {"progressive", "raycast"}) {
        std::vector<Pfm> images;
        for (const char* n : {"1", "3"}) {
            std::string img = d + "/" + method + n + ".pfm", st = d + "/" + method + n + ".json";
            Run r = isfc({"render", kSphere, "-o", img, "--stats", st, "--method", method, "--threads", n, "--width", "120",
                          "--height", "90", "-q"});
            INFO(method << " " << n << ": " << r.err);
            REQUIRE(r.status == 0);
            CHECK(json_value(isf::test::read_text(st), "threads") == n);
            images.push_back(read_pfm(img));
        }
        CHECK(images[0].px == images[1].px);
    }
    // without --threads: one a core
    Run r = isfc({"render", kSphere, "-o", d + "/all.pfm", "--stats", d + "/all.json", "--width", "64", "--height", "48", "-q"});
    REQUIRE(r.status == 0);
    CHECK(std::stoi(json_value(isf::test::read_text(d + "/all.json"), "threads")) >= 1);
}

TEST_CASE("isfc render --lod: octaves dropped where the scene has them, said in the statistics", "[cli][render][lod]") {
    std::string d = fresh_dir("lod");
    const std::string fbm = isf::test::source_path("bench/scenes/fbm8.isf");
    auto run = [&](const std::string& file, const std::string& name, std::vector<std::string> extra) {
        std::vector<std::string> args{"render", file, "-o", d + "/" + name + ".pfm", "--stats", d + "/" + name + ".json",
                                      "--width", "80", "--height", "60", "-q"};
        args.insert(args.end(), extra.begin(), extra.end());
        Run r = isfc_in(args);
        INFO(name << ": " << r.err);
        REQUIRE(r.status == 0);
        return read_pfm(d + "/" + name + ".pfm");
    };
    Pfm exact = run(fbm, "exact", {}), zero = run(fbm, "zero", {"--lod", "0"}), one = run(fbm, "one", {"--lod", "1"});
    CHECK(exact.px == zero.px);
    CHECK(exact.px != one.px);
    CHECK(std::stod(json_value(isf::test::read_text(d + "/one.json"), "lod")) == 1);
    CHECK(std::stod(json_value(isf::test::read_text(d + "/exact.json"), "lod")) == 0);
    // the sphere has no octaves: the same image, and no level of detail in the statistics
    Pfm s0 = run(kSphere, "s0", {}), s1 = run(kSphere, "s1", {"--lod", "1"});
    CHECK(s0.px == s1.px);
    CHECK(std::stod(json_value(isf::test::read_text(d + "/s1.json"), "lod")) == 0);
}

TEST_CASE("isfc render --no-refine: Perlin's ranges without the second-order form, more cell tests", "[cli][render][noise]") {
    std::string d = fresh_dir("refine");
    const std::string fig4 = isf::test::source_path("examples/paper/fig4_perlin1.isf");
    auto evals = [&](const std::string& name, std::vector<std::string> extra) {
        std::vector<std::string> args{"render", fig4, "-o", d + "/" + name + ".png", "--stats", d + "/" + name + ".json",
                                      "--width", "120", "--height", "90", "--threads", "1", "-q"};
        args.insert(args.end(), extra.begin(), extra.end());
        Run r = isfc_in(args);
        INFO(name << ": " << r.err);
        REQUIRE(r.status == 0);
        return std::stod(json_value(isf::test::read_text(d + "/" + name + ".json"), "raa_evals"));
    };
    double refined = evals("refined", {}), plain = evals("plain", {"--no-refine"});
    INFO("rAA evaluations: " << refined << " with the second-order form, " << plain << " without");
    // the narrower ranges decide cells sooner (at this size about 20 % fewer tests)
    CHECK(refined < 0.95 * plain);
    CHECK(isfc_in({"render", fig4, "-o", d + "/x.png", "--no-refine=1"}).status == 2);
}

TEST_CASE("isfc render: bad paths and sizes fail cleanly, write nothing, never overwrite the input", "[cli][render]") {
    std::string d = fresh_dir("bad");
    auto fails = [&](std::initializer_list<std::string> args, const std::string& message) {
        Run r = isfc(args);
        INFO(r.err);
        CHECK(r.status == 1);
        CHECK(r.err.rfind("isfc: error: ", 0) == 0);
        CHECK(has(r.err, message));
    };
    fails({"render", kSphere, "-o", d + "/missing/x.png"}, "does not exist");
    fails({"render", kSphere, "-o", d + "/x.unknownext"}, "unknown image format '.unknownext'");
    fails({"render", kSphere, "-o", d + "/noext"}, "has no extension");
    std::system(("mkdir '" + d + "/dir.png'").c_str());
    fails({"render", kSphere, "-o", d + "/dir.png"}, "is a directory");
    fails({"render", kSphere, "-o", d + "/x.png", "--aov", "depth=" + d + "/x.png"}, "is given as two outputs");
    fails({"render", kSphere, "-o", d + "/x.png", "--snapshots", d + "/nope/deeper", "--every", "5"},
          "cannot make the snapshot directory");
    fails({"render", kSphere, "-o", d + "/x.png", "--snapshots", kSphere, "--every", "5"}, "is not a directory");
    fails({"render", kSphere, "-o", d + "/x.png", "--stats", d + "/nope/s.json"}, "does not exist");
    fails({"render", kSphere, "-o", d + "/x.png", "--width", "16384", "--height", "16384"}, "is not supported");
    fails({"render", d + "/no-such-scene.isf", "-o", d + "/x.png"}, "cannot read");
    CHECK(listing(d) == std::vector<std::string>{"dir.png"});
    // the output is the input
    std::string scene = write_file("scene.png", isf::test::read_text(kSphere));
    std::string before = isf::test::read_text(scene);
    fails({"render", scene, "-o", scene}, "is the input file");
    CHECK(isf::test::read_text(scene) == before);
    // a scene with errors: diagnostics, no image
    std::string bad = write_file("bad.isf", "surface = length(p) - ;\n");
    Run e = isfc({"render", bad, "-o", d + "/y.png"});
    CHECK(e.status == 1);
    CHECK(has(e.err, "bad.isf:1:23: error:"));
    CHECK(!exists(d + "/y.png"));
}
