// The fuzz targets' regressions (tests/fuzz/regressions/<target>/), replayed in the normal suite through
// the targets' own code: the fuzz targets are compiled here with other entry names.  A target aborts
// the process on any failure (a mismatch between the JIT and the interpreter, an internal compiler
// error, a bad graph), which fails this test.
#define ISF_FUZZ_ENTRY isf_fuzz_frontend_entry
#include "fuzz/fuzz_frontend.cpp"
#undef ISF_FUZZ_ENTRY
#define ISF_FUZZ_ENTRY isf_fuzz_diff_entry
#include "fuzz/fuzz_diff.cpp"
#undef ISF_FUZZ_ENTRY

#include "support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

namespace {

std::vector<std::string> regression_files(const std::string& target) {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(isf::test::source_path("tests/fuzz/regressions/" + target)))
        if (e.is_regular_file()) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    return files;
}

void replay(const std::string& target, int (*entry)(const uint8_t*, size_t)) {
    auto files = regression_files(target);
    CHECK(!files.empty());
    for (const auto& f : files) {
        INFO(f);
        std::string bytes = isf::test::read_text(f);
        CHECK(entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()) == 0);
    }
}

} // namespace

TEST_CASE("fuzz regressions: fuzz_frontend", "[unit][fuzz]") { replay("fuzz_frontend", isf_fuzz_frontend_entry); }

TEST_CASE("fuzz regressions: fuzz_diff", "[unit][fuzz]") { replay("fuzz_diff", isf_fuzz_diff_entry); }
