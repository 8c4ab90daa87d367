// Hostile input on the command line.  (1) Every generated hostile source (tests/hostile_inputs.hpp)
// through `isfc check` and `isfc render`, under `timeout 60` and a 2 GiB address-space limit: status
// 1, the expected first error on stderr, no image written.  (2) A table of bad command lines: the
// status (2 for a wrong command line, 1 for a bad file or path), one clear message, nothing on
// stdout, nothing written or overwritten.  (3) The render limits that degrade instead of failing:
// the queue cap and the snapshot cap finish the render and say so.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"
#include "hostile_inputs.hpp"

namespace {

// isfc in dir, under a 2 GiB address-space limit.
Run limited(const std::vector<std::string>& args, const std::string& dir) { return isfc_in(args, dir, 2097152); }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
    return s;
}

} // namespace

TEST_CASE("hostile sources through isfc check and render: an error, status 1, no image", "[cli][hostile]") {
    std::string d = fresh_dir("hostile-src");
    for (const isf::test::Hostile& c : isf::test::hostile_inputs()) {
        std::ofstream(d + "/in.isf", std::ios::binary) << c.source;
        std::string first_line = c.expect.substr(0, c.expect.find(':'));
        for (bool render : {false, true}) {
            Run r = render ? limited({"render", "in.isf", "-o", "out.png", "--width", "32", "--height", "24"}, d)
                           : limited({"check", "in.isf"}, d);
            INFO("case: " << c.name << (render ? " (render)" : " (check)") << "\nstderr:\n" << r.err.substr(0, 1500));
            CHECK(r.status == 1);
            CHECK(r.out.empty());
            CHECK(r.err.rfind("in.isf:" + first_line + ":", 0) == 0);
            CHECK_FALSE(has(r.err, "internal compiler error"));
            CHECK(listing(d) == std::vector<std::string>{"in.isf"});
        }
    }
}

TEST_CASE("bad command lines: a table", "[cli][hostile]") {
    struct Case {
        std::vector<std::string> args; // $D: the case's directory (holding in.isf), $IN: in.isf there
        int status;
        std::string message;
    };
    const std::vector<Case> cases = {
        // unknown flags and missing values
        {{"render", "$IN", "-o", "$D/x.png", "--widht", "10"}, 2, "unknown option '--widht' for 'render'"},
        {{"render", "$IN", "-o", "$D/x.png", "-W"}, 2, "unknown option '-W'"},
        {{"render", "$IN", "-o"}, 2, "option '-o' needs an output path"},
        {{"render", "$IN", "-o", "$D/x.png", "--width"}, 2, "option '--width' needs a number of pixels"},
        {{"render", "$IN", "-o", "$D/x.png", "--method"}, 2, "option '--method' needs progressive, raycast or reference"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-nodes"}, 2, "option '--max-nodes' needs a number of operations"},
        {{"render", "$IN"}, 2, "'render' needs -o FILE"},
        {{"render", "-o", "$D/x.png"}, 2, "'render' takes one FILE.isf"},
        {{"render", "$IN", "$IN", "-o", "$D/x.png"}, 2, "'render' takes one FILE.isf"},
        // sizes: zero, negative, not numbers, absurdly large
        {{"render", "$IN", "-o", "$D/x.png", "--width", "0"}, 2, "at least one pixel"},
        {{"render", "$IN", "-o", "$D/x.png", "--height", "0"}, 2, "at least one pixel"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", "-5"}, 2, "'--width' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", "abc"}, 2, "'--width' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", "1e3"}, 2, "'--width' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", "12.5"}, 2, "'--width' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", ""}, 2, "'--width' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", "16385"}, 2, "'--width' needs a whole number from 0 to 16384"},
        {{"render", "$IN", "-o", "$D/x.png", "--height", "99999999999999999999999"}, 2, "'--height' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--width", "16384", "--height", "16384"}, 1, "is not supported"},
        {{"render", "$IN", "-o", "$D/x.png", "--time-limit", "nan"}, 2, "'--time-limit' needs a number"},
        {{"render", "$IN", "-o", "$D/x.png", "--time-limit", "-1"}, 2, "'--time-limit' needs a number"},
        {{"render", "$IN", "-o", "$D/x.png", "--time-limit", "1e999"}, 2, "'--time-limit' needs a number"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-iterations", "-3"}, 2, "'--max-iterations' needs a whole number"},
        {{"render", "$IN", "-o", "$D/x.png", "--samples", "0", "--method", "reference"}, 2, "'--samples' needs 1 to 16"},
        {{"render", "$IN", "-o", "$D/x.png", "--samples", "17", "--method", "reference"}, 2, "'--samples' needs a whole number from 0 to 16"},
        {{"render", "$IN", "-o", "$D/x.png", "--refine-leaves", "3"}, 2, "'--refine-leaves' needs a whole number from 0 to 2"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-queue-mb", "0"}, 2, "'--max-queue-mb' needs at least 1 MiB"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-snapshots", "0"}, 2, "'--max-snapshots' needs at least 1 file"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-nodes", "x"}, 2, "'--max-nodes' needs a whole number from 0 to 2000000"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-nodes", "3000000"}, 2, "'--max-nodes' needs a whole number from 0 to 2000000"},
        {{"check", "$IN", "--compile-time-limit", "-1"}, 2, "'--compile-time-limit' needs a number from 0 to"},
        {{"compare", "$D/a.exr", "$D/b.exr", "--max-nodes", "5"}, 2, "'compare' does not take the option '--max-nodes'"},
        {{"eval", "$IN", "nan", "0", "0"}, 2, "'nan' is not a finite number"},
        {{"eval", "$IN", "1", "2"}, 2, "'eval' takes FILE X Y Z"},
        // limits of the compiler reached on an ordinary file
        {{"check", "$IN", "--max-nodes", "3"}, 1, "error: the surface needs"},
        {{"render", "$IN", "-o", "$D/x.png", "--max-nodes", "3"}, 1, "error: the surface needs"},
        // paths: missing or unwritable directories, unknown extensions, the input as the output
        // ($SCENE: the scene again, under an image's name)
        {{"render", "$IN", "-o", "$D/missing/x.png"}, 1, "does not exist"},
        {{"render", "$IN", "-o", "/proc/x.png", "--width", "4", "--height", "3"}, 1, "cannot write '/proc/x.png'"},
        {{"render", "$IN", "-o", "$D/x.xyz"}, 1, "unknown image format '.xyz'"},
        {{"render", "$IN", "-o", "$D/x"}, 1, "has no extension"},
        {{"render", "$IN", "-o", ""}, 1, "an empty output path"},
        {{"render", "$IN", "-o", "$IN"}, 1, "unknown image format '.isf'"},
        {{"render", "$SCENE", "-o", "$SCENE"}, 1, "is the input file"},
        {{"render", "$SCENE", "-o", "$D/../case/scene.png"}, 1, "is the input file"},
        {{"render", "$SCENE", "-o", "$D/x.png", "--aov", "depth=$SCENE"}, 1, "is the input file"},
        {{"render", "$IN", "-o", "$D/x.png", "--stats", "$IN"}, 1, "is the input file"},
        {{"render", "$IN", "-o", "$D/x.png", "--aov", "depth=$D/x.png"}, 1, "is given as two outputs"},
        {{"render", "$IN", "-o", "$D/x.png", "--stats", "$D/no/s.json"}, 1, "does not exist"},
        {{"render", "$IN", "-o", "$D/x.png", "--snapshots", "$D/no/deeper", "--every", "5"}, 1, "cannot make the snapshot directory"},
        {{"render", "$IN", "-o", "$D/x.png", "--snapshots", "$IN", "--every", "5"}, 1, "is not a directory"},
        // inputs that are not .isf files
        {{"render", "$D/none.isf", "-o", "$D/x.png"}, 1, "cannot read"},
        {{"render", "$D", "-o", "$D/x.png"}, 1, "directory"},
        {{"render", "/dev/null", "-o", "$D/x.png"}, 1, "not a regular file"},
        {{"check", "/dev/zero"}, 1, "not a regular file"},
        {{"compare", "$IN", "$IN"}, 1, "cannot read"},
        {{"compare", "$D/a.exr", "$D/b.exr"}, 1, "cannot read"},
        {{"import", "$IN", "-o", "$D/x.isf"}, 2, "'import' reads a .vm file"},
    };
    for (const Case& c : cases) {
        std::string d = fresh_dir("case");
        std::string in = d + "/in.isf", text = isf::test::read_text(kSphere);
        std::ofstream(in, std::ios::binary) << text;
        std::ofstream(d + "/scene.png", std::ios::binary) << text;
        std::vector<std::string> args;
        for (const std::string& a : c.args)
            args.push_back(replace_all(replace_all(replace_all(a, "$IN", in), "$SCENE", d + "/scene.png"), "$D", d));
        Run r = limited(args, d);
        std::string line;
        for (const std::string& a : args) line += " " + a;
        INFO("isfc" << line << "\nstatus " << r.status << "\nstderr:\n" << r.err);
        CHECK(r.status == c.status);
        CHECK(r.out.empty());
        // a message of isfc's, or a diagnostic in the source ("FILE:LINE:COL: error: ...")
        CHECK((r.err.rfind("isfc: error: ", 0) == 0 || r.err.rfind(in + ":", 0) == 0));
        CHECK(has(r.err, c.message));
        if (c.status == 2) CHECK(has(r.err, "isfc --help"));
        // nothing written, nothing left behind, the inputs untouched
        CHECK(listing(d) == std::vector<std::string>{"in.isf", "scene.png"});
        CHECK(isf::test::read_text(in) == text);
        CHECK(isf::test::read_text(d + "/scene.png") == text);
    }
}

TEST_CASE("render limits degrade gracefully and say so", "[cli][hostile]") {
    std::string d = fresh_dir("degrade");
    // the queue cap: the render completes, coarser where cells did not fit, with a warning
    // (one thread: with several, how full the queues get depends on who refines what)
    // (1200 x 900: at 800 x 600 the band leaves keep the sphere's queue under 1 MiB, 0.57 MB)
    Run q = limited({"render", kSphere, "-o", "q.png", "--width", "1200", "--height", "900", "--max-queue-mb", "1",
                     "--stats", "q.json", "--threads", "1"},
                    d);
    INFO(q.err);
    CHECK(q.status == 0);
    std::string stats = isf::test::read_text(d + "/q.json");
    CHECK(has(stats, "\"done\": true"));
    CHECK(has(stats, "\"peak_queue_bytes\": 1048560")); // 26214 cells of 40 bytes
    CHECK_FALSE(has(stats, "\"queue_dropped\": 0,"));
    CHECK(has(q.err, "isfc: warning: the cell queue reached its cap (26214 cells, 1.0 MiB)"));
    // several threads: the cap holds over all their queues together
    Run q3 = limited({"render", kSphere, "-o", "q3.png", "--width", "1200", "--height", "900", "--max-queue-mb", "1",
                      "--stats", "q3.json", "--threads", "3"},
                     d);
    CHECK(q3.status == 0);
    std::string s3 = isf::test::read_text(d + "/q3.json");
    CHECK(has(s3, "\"done\": true"));
    CHECK(std::stoull(s3.substr(s3.find("\"peak_queue_bytes\": ") + 20)) <= 1048560);
    // without the cap at this size, no warning
    Run full = limited({"render", kSphere, "-o", "f.png", "--width", "400", "--height", "300", "--stats", "f.json"}, d);
    CHECK(full.status == 0);
    CHECK(has(isf::test::read_text(d + "/f.json"), "\"queue_dropped\": 0,"));
    CHECK_FALSE(has(full.err, "warning"));
    // the snapshot cap: at most N files, the last the final state
    Run s = limited({"render", kSphere, "-o", "s.png", "--width", "64", "--height", "48", "--snapshots", "snaps", "--every",
                     "10", "--max-snapshots", "4"},
                    d);
    INFO(s.err);
    CHECK(s.status == 0);
    std::vector<std::string> snaps = listing(d + "/snaps");
    REQUIRE(snaps.size() == 4);
    CHECK(snaps[0] == "snapshot_000000010.png");
    CHECK(snaps[2] == "snapshot_000000030.png");
    CHECK(has(s.err, "isfc: warning: wrote 4 snapshots, the most --max-snapshots allows (4)"));
}
