// isfc compare TEST.exr REF.exr [--json FILE]: the error of one render against another (normally the
// reference renderer's), both image sets of `isfc render --aov all=FILE.exr`; the metrics of
// isf/metrics.h.
#include "cli.hpp"
#include "image_io.hpp"

#include "isf/metrics.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace isf::cli {

namespace {

std::string num(double v) {
    if (!std::isfinite(v)) return v > 0 ? "1e999" : (v < 0 ? "-1e999" : "null");
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

} // namespace

std::string metrics_json(const isf_metrics& m) {
    auto u = [](uint64_t v) { return std::to_string(v); };
    std::string j = "{\n";
    j += "  \"width\": " + std::to_string(m.width) + ", \"height\": " + std::to_string(m.height) + ",\n";
    j += "  \"ref_covered\": " + u(m.ref_covered) + ", \"test_covered\": " + u(m.test_covered) + ",\n";
    j += "  \"dilation\": " + u(m.dilation) + ", \"erosion\": " + u(m.erosion) + ",\n";
    j += "  \"coverage_error_pct\": " + num(m.coverage_error) + ",\n";
    j += "  \"dilation_pct\": " + num(m.dilation_pct) + ", \"erosion_pct\": " + num(m.erosion_pct) + ",\n";
    j += "  \"silhouette\": " + u(m.silhouette) + ",\n";
    j += "  \"dilation_px\": " + num(m.dilation_px) + ", \"erosion_px\": " + num(m.erosion_px) + ",\n";
    j += "  \"depth_pixels\": " + u(m.depth_pixels) + ",\n";
    j += "  \"depth_mean\": " + num(m.depth_mean) + ", \"depth_p95\": " + num(m.depth_p95) + ", \"depth_max\": " +
         num(m.depth_max) + ",\n";
    j += "  \"rmse\": " + num(m.rmse) + ", \"psnr\": " + num(m.psnr) + "\n}\n";
    return j;
}

int cmd_compare(const Args& a) {
    a.only({"--json"});
    if (a.positional.size() != 2) usage_error("'compare' takes two image sets: TEST.exr REF.exr");
    const std::string& tp = a.positional[0];
    const std::string& rp = a.positional[1];
    std::string json = a.value("--json");
    if (!json.empty()) {
        std::string why = check_output_file(json, tp);
        if (why.empty()) why = check_output_file(json, rp);
        if (!why.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", why.c_str());
            return 1;
        }
    }
    ImageSet t, r;
    for (auto [path, set] : {std::pair{&tp, &t}, std::pair{&rp, &r}}) {
        std::string e = read_image_set(*path, *set);
        if (!e.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", e.c_str());
            return 1;
        }
    }
    if (t.width != r.width || t.height != r.height) {
        std::fprintf(stderr, "isfc: error: the images differ in size: '%s' is %d x %d, '%s' is %d x %d\n", tp.c_str(),
                     t.width, t.height, rp.c_str(), r.width, r.height);
        return 1;
    }
    if (std::fabs(t.pixel_angle - r.pixel_angle) > 1e-9 * r.pixel_angle)
        std::fprintf(stderr, "isfc: warning: the two images were rendered with different fields of view\n");
    isf_metrics m;
    if (isf_compare_images(t.width, t.height, t.rgb.data(), t.depth.data(), r.rgb.data(), r.depth.data(), r.pixel_angle, &m) != 0) {
        std::fprintf(stderr, "isfc: error: cannot compare the images (out of memory)\n");
        return 1;
    }
    std::printf("%s (%s) against %s (%s), %d x %d\n", tp.c_str(), t.method.c_str(), rp.c_str(), r.method.c_str(), m.width, m.height);
    std::printf("  coverage error  %.4g %%  (%llu pixels of %llu covered by the reference)\n", m.coverage_error,
                (unsigned long long)(m.dilation + m.erosion), (unsigned long long)m.ref_covered);
    std::printf("    dilation      %llu pixels, %.4g %%, %.4g px of silhouette (%llu px long)\n", (unsigned long long)m.dilation,
                m.dilation_pct, m.dilation_px, (unsigned long long)m.silhouette);
    std::printf("    erosion       %llu pixels, %.4g %%, %.4g px of silhouette\n", (unsigned long long)m.erosion, m.erosion_pct,
                m.erosion_px);
    std::printf("  depth error     mean %.4g, p95 %.4g, max %.4g pixel footprints (%llu pixels)\n", m.depth_mean, m.depth_p95,
                m.depth_max, (unsigned long long)m.depth_pixels);
    std::printf("  shaded image    RMSE %.4g, PSNR %.4g dB\n", m.rmse, m.psnr);
    if (!json.empty()) {
        std::string e = write_text_file(json, metrics_json(m));
        if (!e.empty()) {
            std::fprintf(stderr, "isfc: error: %s\n", e.c_str());
            return 1;
        }
    }
    return 0;
}

} // namespace isf::cli
