#include "diagnostics.hpp"

#include <algorithm>

namespace isf {

Diagnostic& Diagnostics::error(Span span, std::string message) {
    errors_++;
    if (errors_ > kMaxErrors) return dropped_ = Diagnostic{};
    list_.push_back({Severity::Error, span, std::move(message), {}});
    return list_.back();
}

Diagnostic& Diagnostics::warning(Span span, std::string message) {
    if (list_.size() > 4 * kMaxErrors) return dropped_ = Diagnostic{};
    list_.push_back({Severity::Warning, span, std::move(message), {}});
    return list_.back();
}

void Diagnostics::note(Span span, std::string message) {
    if (errors_ > kMaxErrors || list_.empty()) return;
    list_.back().notes.push_back({Severity::Note, span, std::move(message), {}});
}

// Whether a valid UTF-8 sequence starts at s[i] (or s[i] continues one that started before).
static bool valid_utf8_at(std::string_view s, size_t i) {
    size_t start = i;
    while (start > 0 && i - start < 3 && (uint8_t(s[start]) & 0xC0) == 0x80) start--;
    unsigned char c = uint8_t(s[start]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || start + n <= i || start + n > s.size()) return false;
    for (size_t k = 1; k < n; k++)
        if ((uint8_t(s[start + k]) & 0xC0) != 0x80) return false;
    return true;
}

static void format_one(std::string& out, const SourceManager& sm, const Diagnostic& d, bool color) {
    const char* label = d.severity == Severity::Error ? "error" : d.severity == Severity::Warning ? "warning" : "note";
    const char* label_color = d.severity == Severity::Error ? "\033[1;31m" : d.severity == Severity::Warning ? "\033[1;35m" : "\033[1;36m";
    bool has_file = d.span.file < sm.size();
    LineCol lc = has_file ? sm.line_col(d.span.file, d.span.begin) : LineCol{};
    if (color) out += "\033[1m";
    if (has_file) {
        out += sm.name(d.span.file) + ":" + std::to_string(lc.line) + ":" + std::to_string(lc.col) + ": ";
    } else {
        out += "isfc: ";
    }
    if (color) out += label_color;
    out += label;
    out += ": ";
    if (color) out += "\033[0m\033[1m";
    out += d.message;
    if (color) out += "\033[0m";
    out += "\n";
    if (!has_file) return;
    std::string_view line = sm.line_text(d.span.file, lc.line);
    // Keep the printed line readable: replace control characters, cap the length.
    std::string shown, caret;
    uint32_t col = 1;
    uint32_t span_cols = 0;
    {
        LineCol end = sm.line_col(d.span.file, d.span.end);
        span_cols = end.line == lc.line && end.col > lc.col ? end.col - lc.col : 1;
    }
    // A column beyond the part shown: show the line from a little before it, after "...", so that
    // the caret stays under the right character.
    size_t from = 0;
    if (lc.col > 300) {
        uint32_t skip = lc.col - 60, seen = 0;
        while (from < line.size()) {
            if ((uint8_t(line[from]) & 0xC0) != 0x80 && seen++ == skip) break;
            from++;
        }
        shown = caret = "...";
        col = skip + 1;
        for (char& c : caret) c = ' ';
    }
    for (size_t i = from; i < line.size() && shown.size() < 400; i++) {
        unsigned char ch = uint8_t(line[i]);
        bool lead = (ch & 0xC0) != 0x80;
        if (ch == '\t') {
            shown += '\t';
        } else if (ch < 0x20 || ch == 0x7f) {
            shown += ' ';
        } else if (ch >= 0x80 && !valid_utf8_at(line, i)) {
            shown += '?'; // never echo a broken sequence to the terminal
            lead = true;
        } else {
            shown += char(ch);
        }
        if (!lead) continue;
        if (col < lc.col) caret += ch == '\t' ? '\t' : ' ';
        col++;
    }
    out += shown + "\n";
    if (color) out += "\033[1;32m";
    out += caret + "^";
    for (uint32_t i = 1; i < span_cols && i < 200; i++) out += '~';
    if (color) out += "\033[0m";
    out += "\n";
}

std::string format_diagnostic(const SourceManager& sm, const Diagnostic& d, bool color) {
    std::string out;
    format_one(out, sm, d, color);
    for (const Diagnostic& n : d.notes) format_one(out, sm, n, color);
    return out;
}

std::string format_diagnostics(const SourceManager& sm, const Diagnostics& diags, bool color) {
    std::string out;
    for (const Diagnostic& d : diags.all()) out += format_diagnostic(sm, d, color);
    size_t n = diags.error_count();
    if (n > Diagnostics::kMaxErrors)
        out += "isfc: note: " + std::to_string(n - Diagnostics::kMaxErrors) + " more errors not shown\n";
    if (n > 1) out += std::to_string(n) + " errors generated.\n";
    return out;
}

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two adjacent
// characters each count 1 (so "fvo" is 1 from "fov").
size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<size_t> prev2(b.size() + 1), prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); j++) prev[j] = j;
    for (size_t i = 1; i <= a.size(); i++) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); j++) {
            size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = std::min(cur[j], prev2[j - 2] + 1);
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string closest_name(std::string_view name, const std::vector<std::string>& candidates) {
    size_t limit = std::max<size_t>(1, name.size() / 3);
    std::string best;
    size_t best_d = limit + 1;
    for (const std::string& c : candidates) {
        if (c == name) continue;
        size_t d = edit_distance(name, c);
        if (d < best_d || (d == best_d && c < best)) {
            best_d = d;
            best = c;
        }
    }
    return best_d <= limit ? best : std::string();
}

} // namespace isf
