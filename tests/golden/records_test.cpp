// The shading records' memory is bounded: records no pixel shows any more are dropped (compacted)
// once there are max_records of them, and the image is bit for bit the image without compaction.
// The renders here are previewed (a snapshot every few hundred iterations, one thread): a render
// that no one looks at shades only its leaves, one record a pixel or so, and the records pile up
// where snapshots show the inner cells.
#include <catch2/catch.hpp>

#include "render_support.hpp"

#include <cstdint>
#include <cstring>

using namespace isf;
using namespace isf::test;

TEST_CASE("record compaction: bounded records, the same image", "[golden][render][memory]") {
    for (const char* file : {"examples/sphere.isf", "examples/csg.isf"}) {
        std::string src = read_text(source_path(file));
        isf_render_options o;
        isf_render_options_default(&o);
        o.threads = 1;
        o.max_records = UINT64_MAX; // never compacted
        // (320 x 240: at 96 x 72 the band leaves finish the sphere in too few records to compact often)
        const int W = 320, H = 240;
        Rendered plain = SceneRenderer(src, W, H, ISF_METHOD_PROGRESSIVE, &o).finish_previewed(100);
        o.max_records = 1000; // compacted many times
        Rendered packed = SceneRenderer(src, W, H, ISF_METHOD_PROGRESSIVE, &o).finish_previewed(100);
        INFO(file << ": " << plain.stats.records << " records written, " << packed.stats.compactions << " compactions");
        REQUIRE(plain.stats.done);
        REQUIRE(packed.stats.done);
        CHECK(plain.stats.compactions == 0);
        CHECK(packed.stats.compactions >= 3);
        CHECK(packed.stats.records == plain.stats.records);
        CHECK(packed.stats.iterations == plain.stats.iterations);
        // live records: fewer, and at most two a pixel (one a pixel right after a compaction, then the
        // threshold doubles what survived)
        CHECK(plain.stats.records_live == plain.stats.records);
        CHECK(packed.stats.records_live < plain.stats.records_live);
        CHECK(packed.stats.records_live <= 2 * (W * H + 1));
        require_same_buffers(plain, packed);
    }
}

TEST_CASE("record compaction: the default keeps about two records a pixel", "[golden][render][memory]") {
    // thin leaves (1/50 of a footprint deep) make many records a pixel (without band leaves, which
    // finish most of the sphere's pixels with one record each)
    std::string src = read_text(source_path("examples/sphere.isf"));
    isf_render_options o;
    isf_render_options_default(&o);
    o.leaf_depth = 0.02;
    o.no_band_leaves = 1;
    o.threads = 1;
    Rendered r = SceneRenderer(src, 400, 300, ISF_METHOD_PROGRESSIVE, &o).finish_previewed(1000);
    o.max_records = UINT64_MAX;
    Rendered plain = SceneRenderer(src, 400, 300, ISF_METHOD_PROGRESSIVE, &o).finish_previewed(1000);
    size_t npix = 400 * 300;
    INFO(r.stats.records << " records written, " << r.stats.records_live << " live, " << r.stats.compactions
                         << " compactions; memory " << r.stats.memory_bytes << " against " << plain.stats.memory_bytes);
    CHECK(r.stats.records > 2 * npix); // the render writes more than the threshold ...
    CHECK(r.stats.compactions >= 1);   // ... so it compacted
    CHECK(r.stats.records_live <= 2 * npix);
    CHECK(r.stats.memory_bytes < plain.stats.memory_bytes);
    CHECK(r.rgb == plain.rgb);
}
