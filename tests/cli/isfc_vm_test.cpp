// Peer models (.vm) on the command line: `isfc import FILE.vm -o FILE.isf`, and check, eval and render
// reading a .vm file directly.  Errors: a diagnostic at the .vm line and column and status 1, a wrong
// command line status 2; nothing half-written, the input never overwritten.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include "lang/vm.hpp"

#include <cstring>
#include <sys/stat.h>

namespace {

// A sphere of radius 0.5, as Fidget writes models.
const char* const kBallVm = "# a ball\n"
                            "_0 var-x\n_1 square _0\n_2 var-y\n_3 square _2\n_4 add _1 _3\n_5 var-z\n_6 square _5\n"
                            "_7 add _4 _6\n_8 sqrt _7\n_9 const 0.5\n_a sub _8 _9\n";

// The pixels of a one-channel PFM file (row 0 at the bottom).
std::vector<float> pfm_pixels(const std::string& path, int w, int h) {
    std::string s = isf::test::read_text(path);
    size_t n = size_t(w) * h;
    REQUIRE(s.size() > n * 4);
    std::vector<float> px(n);
    std::memcpy(px.data(), s.data() + s.size() - n * 4, n * 4);
    return px;
}

} // namespace

TEST_CASE("isfc import writes the isf translation of a .vm file", "[cli][vm]") {
    std::string vm = write_file("ball.vm", kBallVm);
    std::string out = scratch() + "/ball.isf";
    Run r = isfc({"import", vm, "-o", out});
    INFO(r.err);
    CHECK(r.status == 0);
    CHECK(r.out.empty());
    CHECK(r.err == "isfc: wrote " + out + "\n");
    std::string isf, err;
    REQUIRE(isf::vm_to_isf(vm, kBallVm, isf, err));
    CHECK(isf::test::read_text(out) == isf);
    CHECK(isf.rfind("// a ball\nlet v_0 = x;\nlet v_1 = v_0 * v_0;\n", 0) == 0);

    // the written file is isf, with the same value as the .vm file
    Run c = isfc({"check", out});
    CHECK(c.status == 0);
    Run a = isfc({"eval", out, "1", "0", "0"});
    Run b = isfc({"eval", vm, "1", "0", "0"});
    CHECK(a.status == 0);
    CHECK(has(a.out, "f(1, 0, 0) = 0.5\n"));
    CHECK(a.out == b.out);

    // importing again replaces the file
    Run again = isfc({"import", vm, "-o", out});
    CHECK(again.status == 0);
    CHECK(isf::test::read_text(out) == isf);
}

TEST_CASE("isfc check, eval and render read a .vm file", "[cli][vm]") {
    std::string vm = write_file("ball2.VM", kBallVm);
    Run c = isfc({"check", vm});
    CHECK(c.status == 0);
    CHECK(c.out.empty());
    CHECK(c.err.empty());
    Run t = isfc({"check", "--timings", vm});
    CHECK(t.status == 0);
    CHECK(t.out.rfind(vm + ": ok: ", 0) == 0);

    Run e = isfc({"eval", vm, "0", "0", "0"});
    CHECK(e.status == 0);
    CHECK(has(e.out, "f(0, 0, 0) = -0.5\n"));

    Run ir = isfc({"emit-ir", vm});
    CHECK(ir.status == 0);
    CHECK(has(ir.out, "= sqrt %"));

    // the default view looks at the origin down -z and frames [-1, 1] vertically: the ball covers the
    // middle of the image and not its corners
    std::string img = scratch() + "/ball.pfm", cov = scratch() + "/ball-coverage.pfm";
    Run r = isfc({"render", vm, "-o", img, "--aov", "coverage=" + cov, "--width", "64", "--height", "48", "-q"});
    INFO(r.err);
    REQUIRE(r.status == 0);
    std::vector<float> px = pfm_pixels(cov, 64, 48);
    CHECK(px[24 * 64 + 32] == 1.0f);
    CHECK(px[0] == 0.0f);
    CHECK(px[47 * 64 + 63] == 0.0f);
    // across the middle row, about half the width of the image's height is covered
    int covered = 0;
    for (int i = 0; i < 64; i++) covered += px[24 * 64 + i] > 0.5f;
    CHECK(covered > 16);
    CHECK(covered < 32);
}

TEST_CASE("isfc: errors in a .vm file point at its line and column", "[cli][vm]") {
    std::string vm = write_file("bad-op.vm", "_0 var-x\n_1 frob _0\n");
    std::string out = scratch() + "/bad-op.isf";
    for (const char* cmd : {"check", "import"}) {
        Run r = std::string(cmd) == "check" ? isfc({"check", vm}) : isfc({"import", vm, "-o", out});
        INFO(cmd << ": " << r.err);
        CHECK(r.status == 1);
        CHECK(r.out.empty());
        CHECK(r.err == vm + ":2:4: error: unknown opcode 'frob'\n_1 frob _0\n   ^~~~\n");
    }
    CHECK(!exists(out));

    std::string later = write_file("later.vm", "_0 var-x\n\n_1 add _0 _2\n_2 var-y\n");
    Run l = isfc({"render", later, "-o", scratch() + "/later.png"});
    CHECK(l.status == 1);
    CHECK(l.err.rfind(later + ":3:11: error: '_2' is used before its definition on line 4", 0) == 0);
    CHECK(!exists(scratch() + "/later.png"));

    // a problem that the isf compiler finds (an invalid UTF-8 byte in a comment) is at the .vm line too
    std::string utf = write_file("utf.vm", "_0 var-x\n# bad \xff byte\n_1 neg _0\n");
    Run u = isfc({"import", utf, "-o", scratch() + "/utf.isf"});
    CHECK(u.status == 1);
    CHECK(u.err.rfind(utf + ":2:", 0) == 0);
    CHECK(!exists(scratch() + "/utf.isf"));

    std::string empty = write_file("empty.vm", "# nothing\n");
    Run n = isfc({"check", empty});
    CHECK(n.status == 1);
    CHECK(n.err.rfind(empty + ":1:1: error: no clauses", 0) == 0);
}

TEST_CASE("isfc import: bad outputs fail cleanly, write nothing, never overwrite the input", "[cli][vm]") {
    std::string vm = write_file("in.vm", kBallVm);
    auto fails = [&](const std::string& out, const std::string& message) {
        Run r = isfc({"import", vm, "-o", out});
        INFO(r.err);
        CHECK(r.status == 1);
        CHECK(r.out.empty());
        CHECK(r.err.rfind("isfc: error: ", 0) == 0);
        CHECK(has(r.err, message));
    };
    fails(scratch() + "/missing/x.isf", "does not exist");
    fails(scratch(), "is a directory");
    fails(vm, "is the input file");
    CHECK(isf::test::read_text(vm) == kBallVm);
    // the input through another path is still the input
    fails(scratch() + "/./in.vm", "is the input file");
    CHECK(isf::test::read_text(vm) == kBallVm);
    CHECK(!exists(scratch() + "/missing"));

    // an existing output is left as it was when the translation fails
    std::string keep = write_file("keep.isf", "surface = length(p) - 1;\n");
    std::string bad = write_file("bad.vm", "_0 var-x\n_1 const 1.2.3\n");
    Run r = isfc({"import", bad, "-o", keep});
    CHECK(r.status == 1);
    CHECK(r.err.rfind(bad + ":2:10: error: '1.2.3' is not a number", 0) == 0);
    CHECK(isf::test::read_text(keep) == "surface = length(p) - 1;\n");

    Run m = isfc({"import", scratch() + "/no-such.vm", "-o", scratch() + "/no-such.isf"});
    CHECK(m.status == 1);
    CHECK(has(m.err, "cannot read"));
    CHECK(!exists(scratch() + "/no-such.isf"));
}

TEST_CASE("isfc import: wrong command lines exit with 2", "[cli][vm]") {
    std::string vm = write_file("cl.vm", kBallVm);
    check_usage_error(isfc({"import"}), "'import' needs a FILE.vm");
    check_usage_error(isfc({"import", vm}), "'import' needs -o FILE.isf");
    check_usage_error(isfc({"import", vm, vm, "-o", scratch() + "/cl.isf"}), "'import' takes one FILE.vm");
    check_usage_error(isfc({"import", kSphere, "-o", scratch() + "/cl.isf"}), "'import' reads a .vm file, not '" + kSphere + "'");
    check_usage_error(isfc({"import", vm, "-o", scratch() + "/cl.isf", "--timings"}), "'import' does not take the option '--timings'");
    CHECK(!exists(scratch() + "/cl.isf"));
    Run h = isfc({"--help"});
    CHECK(has(h.out, "  import FILE.vm -o FILE.isf"));
}
