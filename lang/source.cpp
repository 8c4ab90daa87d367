#include "source.hpp"

#include <algorithm>

namespace isf {

uint32_t SourceManager::add(std::string name, std::string text) {
    File f{std::move(name), std::move(text), {0}};
    for (uint32_t i = 0; i < f.text.size(); i++)
        if (f.text[i] == '\n') f.line_starts.push_back(i + 1);
    files_.push_back(std::move(f));
    return uint32_t(files_.size() - 1);
}

LineCol SourceManager::line_col(uint32_t file, uint32_t offset) const {
    const File& f = files_[file];
    if (offset > f.text.size()) offset = uint32_t(f.text.size());
    auto it = std::upper_bound(f.line_starts.begin(), f.line_starts.end(), offset);
    uint32_t line = uint32_t(it - f.line_starts.begin());
    uint32_t start = f.line_starts[line - 1];
    uint32_t col = 1;
    for (uint32_t i = start; i < offset; i++)
        if ((uint8_t(f.text[i]) & 0xC0) != 0x80) col++; // count UTF-8 lead bytes only
    return {line, col};
}

std::string_view SourceManager::line_text(uint32_t file, uint32_t line) const {
    const File& f = files_[file];
    if (line == 0 || line > f.line_starts.size()) return {};
    uint32_t start = f.line_starts[line - 1];
    uint32_t end = line < f.line_starts.size() ? f.line_starts[line] : uint32_t(f.text.size());
    while (end > start && (f.text[end - 1] == '\n' || f.text[end - 1] == '\r')) end--;
    return std::string_view(f.text).substr(start, end - start);
}

} // namespace isf
