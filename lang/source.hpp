// Source files and spans: every token, AST node and diagnostic points back into a file.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace isf {

// A byte range [begin, end) in one file of a SourceManager.
struct Span {
    uint32_t file = 0;
    uint32_t begin = 0;
    uint32_t end = 0;
    static Span merge(Span a, Span b) { return {a.file, a.begin < b.begin ? a.begin : b.begin, a.end > b.end ? a.end : b.end}; }
};

struct LineCol {
    uint32_t line = 1; // 1-based
    uint32_t col = 1;  // 1-based, in code points
};

class SourceManager {
  public:
    // Adds a file; returns its id. The text is kept for the lifetime of the manager.
    uint32_t add(std::string name, std::string text);
    const std::string& name(uint32_t file) const { return files_[file].name; }
    const std::string& text(uint32_t file) const { return files_[file].text; }
    size_t size() const { return files_.size(); }
    LineCol line_col(uint32_t file, uint32_t offset) const;
    // The text of a 1-based line, without its end-of-line characters.
    std::string_view line_text(uint32_t file, uint32_t line) const;

  private:
    struct File {
        std::string name, text;
        std::vector<uint32_t> line_starts;
    };
    std::vector<File> files_;
};

} // namespace isf
