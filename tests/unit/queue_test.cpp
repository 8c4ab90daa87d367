// The refiners' queue (runtime/queue.c, buckets on the log of <f>): every cell comes out once, each
// of the largest <f> left to within a factor 1.25; stealing moves about half and loses nothing.
#include <catch2/catch.hpp>

#include <cstdint>
#include <string>

extern "C" int isf_test_queue_order(uint64_t seed, int n, char* why, size_t len);
extern "C" int isf_test_queue_steal(uint64_t seed, int n, char* why, size_t len);

TEST_CASE("queue: every cell once, each of the largest variance to within a factor 1.25", "[unit][queue]") {
    for (int n : {1, 2, 63, 64, 65, 1000, 5000})
        for (uint64_t seed = 1; seed <= 4; seed++) {
            char why[256] = "";
            int rc = isf_test_queue_order(seed, n, why, sizeof why);
            INFO("n " << n << " seed " << seed << ": " << why);
            CHECK(rc == 0);
        }
}

TEST_CASE("queue: a steal moves half the cells, every priority's share, and loses none", "[unit][queue][threads]") {
    for (int n : {1, 2, 3, 64, 129, 4000})
        for (uint64_t seed = 1; seed <= 3; seed++) {
            char why[256] = "";
            int rc = isf_test_queue_steal(seed, n, why, sizeof why);
            INFO("n " << n << " seed " << seed << ": " << why);
            CHECK(rc == 0);
        }
}
