// bench/error_bench (what bench/run runs): a small run writes its CSV and plot, and its summary has
// every method; bad command lines are refused.  (Its figures are benchmarks, never checked here.)
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include <sys/stat.h>

namespace {

Run bench(const std::string& args) {
    const std::string& d = scratch();
    std::string cmd = "timeout 120 " + quote(std::string(ISF_BINARY_DIR) + "/bench/error_bench") + " " + args + " > " +
                      quote(d + "/bench.out") + " 2> " + quote(d + "/bench.err") + " < /dev/null";
    int w = std::system(cmd.c_str());
    Run r;
    r.status = w != -1 && WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    r.out = isf::test::read_text(d + "/bench.out");
    r.err = isf::test::read_text(d + "/bench.err");
    return r;
}

size_t lines_of(const std::string& text, const std::string& part) {
    size_t n = 0, pos = 0;
    while ((pos = text.find(part, pos)) != std::string::npos) n++, pos += part.size();
    return n;
}

} // namespace

TEST_CASE("bench/error_bench: a small run writes CSV, plot and summary", "[cli][bench]") {
    std::string out = scratch() + "/bench-out";
    Run r = bench("--runs 1 --size 48x36 --out " + quote(out) + " " + quote(kSphere));
    INFO(r.err);
    REQUIRE(r.status == 0);
    std::string csv = isf::test::read_text(out + "/results.csv");
    CHECK(csv.rfind("scene,method,setting,iterations,seconds,coverage_error_pct", 0) == 0);
    CHECK(lines_of(csv, "\nsphere,progressive,") >= 3);
    CHECK(lines_of(csv, "\nsphere,progressive-1,") >= 3);
    CHECK(lines_of(csv, "\nsphere,raycast,,") == 9); // every tenth of the rays
    CHECK(lines_of(csv, "\nsphere,raycast,complete,") == 1);
    CHECK(lines_of(csv, "\nsphere,raycast,tolerance ") == 3);
    CHECK(has(csv, "\nsphere,progressive,complete,"));
    struct stat st;
    CHECK(::stat((out + "/sphere.png").c_str(), &st) == 0);
    CHECK(has(r.out, "sphere                 progressive "));
    CHECK(has(r.out, "progressive reaches the ray caster's final coverage error"));

    Run bad = bench("--frobnicate");
    CHECK(bad.status == 2);
    CHECK(has(bad.err, "unknown option"));
    Run size = bench("--size 0x3 " + quote(kSphere));
    CHECK(size.status == 2);
    Run missing = bench("--runs 1 --out " + quote(out) + " /no/such/file.isf");
    CHECK(missing.status == 1);
    CHECK(has(missing.err, "cannot read"));
}
