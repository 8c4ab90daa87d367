// isfc render --method reference, --aov all=FILE.exr (image sets) and isfc compare: the metrics of
// one render against another, as text and JSON, and the errors of wrong inputs.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include <sys/stat.h>

namespace {

// A number after `key":` in a flat JSON text.
double json_value(const std::string& j, const std::string& key) {
    size_t k = j.find("\"" + key + "\":");
    REQUIRE(k != std::string::npos);
    return std::strtod(j.c_str() + k + key.size() + 3, nullptr);
}

} // namespace

TEST_CASE("isfc compare: a render against the reference, as text and JSON", "[cli][compare]") {
    std::string d = scratch();
    Run ref = isfc({"render", kSphere, "-o", d + "/ref.png", "--method", "reference", "--width", "160", "--height", "120",
                    "--aov", "all=" + d + "/ref.exr", "-q"});
    REQUIRE(ref.status == 0);
    Run prog = isfc({"render", kSphere, "-o", d + "/prog.png", "--width", "160", "--height", "120", "--aov",
                     "all=" + d + "/prog.exr", "-q"});
    REQUIRE(prog.status == 0);
    Run early = isfc({"render", kSphere, "-o", d + "/early.png", "--width", "160", "--height", "120", "--max-iterations",
                      "200", "--aov", "all=" + d + "/early.exr", "-q"});
    REQUIRE(early.status == 0);

    Run same = isfc({"compare", d + "/ref.exr", d + "/ref.exr", "--json", d + "/same.json"});
    INFO(same.err);
    REQUIRE(same.status == 0);
    CHECK(has(same.out, "coverage error  0 %"));
    std::string js = isf::test::read_text(d + "/same.json");
    CHECK(json_value(js, "coverage_error_pct") == 0);
    CHECK(json_value(js, "rmse") == 0);
    CHECK(json_value(js, "psnr") > 900); // +inf, written as 1e999

    Run full = isfc({"compare", d + "/prog.exr", d + "/ref.exr", "--json", d + "/full.json"});
    REQUIRE(full.status == 0);
    CHECK(has(full.out, "(progressive) against"));
    CHECK(has(full.out, "dilation"));
    std::string jf = isf::test::read_text(d + "/full.json");
    // the finished progressive render: no pixel missed, under a pixel of dilation
    CHECK(json_value(jf, "erosion") == 0);
    CHECK(json_value(jf, "dilation_px") <= 1.0);
    CHECK(json_value(jf, "silhouette") > 100);
    CHECK(json_value(jf, "depth_pixels") > 1000);

    Run part = isfc({"compare", d + "/early.exr", d + "/ref.exr", "--json", d + "/early.json"});
    REQUIRE(part.status == 0);
    std::string je = isf::test::read_text(d + "/early.json");
    // 200 iterations in, large cells still cover the background around the sphere
    CHECK(json_value(je, "coverage_error_pct") > json_value(jf, "coverage_error_pct"));
    CHECK(json_value(je, "rmse") > json_value(jf, "rmse"));
}

TEST_CASE("isfc compare and image sets: wrong inputs", "[cli][compare][error]") {
    std::string d = scratch();
    Run ref = isfc({"render", kSphere, "-o", d + "/r.png", "--method", "reference", "--width", "40", "--height", "30",
                    "--aov", "all=" + d + "/r.exr", "-q"});
    REQUIRE(ref.status == 0);
    Run small = isfc({"render", kSphere, "-o", d + "/s.png", "--width", "20", "--height", "30", "--aov",
                      "all=" + d + "/s.exr", "--aov", "depth=" + d + "/depth.exr", "-q"});
    REQUIRE(small.status == 0);

    Run size = isfc({"compare", d + "/s.exr", d + "/r.exr"});
    CHECK(size.status == 1);
    CHECK(has(size.err, "differ in size"));

    Run plain = isfc({"compare", d + "/depth.exr", d + "/r.exr"}); // an EXR, but not an image set
    CHECK(plain.status == 1);
    CHECK(has(plain.err, "is not an image set"));

    Run missing = isfc({"compare", d + "/nothing.exr", d + "/r.exr"});
    CHECK(missing.status == 1);
    CHECK(has(missing.err, "cannot read"));

    Run json_dir = isfc({"compare", d + "/r.exr", d + "/r.exr", "--json", d + "/no/such/dir/x.json"});
    CHECK(json_dir.status == 1);
    CHECK(has(json_dir.err, "does not exist"));
    Run json_input = isfc({"compare", d + "/r.exr", d + "/s.exr", "--json", d + "/r.exr"});
    CHECK(json_input.status == 1);
    CHECK(has(json_input.err, "is the input file"));

    check_usage_error(isfc({"compare", d + "/r.exr"}), "takes two image sets");
    check_usage_error(isfc({"compare", d + "/r.exr", d + "/r.exr", "--width", "3"}), "does not take the option '--width'");
    check_usage_error(isfc({"render", kSphere, "-o", d + "/x.png", "--aov", "all=" + d + "/x.png"}), "must end in .exr");
    check_usage_error(isfc({"render", kSphere, "-o", d + "/x.png", "--samples", "2"}), "is for '--method reference'");
    check_usage_error(isfc({"render", kSphere, "-o", d + "/x.png", "--method", "reference", "--samples", "0"}),
                      "samples per pixel side");
    check_usage_error(isfc({"render", kSphere, "-o", d + "/x.png", "--method", "reference", "--samples", "99"}),
                      "'--samples' needs a whole number from 0 to 16");
    check_usage_error(isfc({"render", kSphere, "-o", d + "/x.png", "--method", "exact"}), "progressive, raycast or reference");
    CHECK_FALSE(exists(d + "/x.png"));
}
