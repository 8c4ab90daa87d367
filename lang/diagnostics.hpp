// Diagnostics: the front end collects them (it never prints); the CLI formats them like a C compiler:
//   file:line:col: error: message
//   <the source line>
//   <a caret under the span>
#pragma once
#include "source.hpp"

#include <string>
#include <vector>

namespace isf {

enum class Severity { Error, Warning, Note };

struct Diagnostic {
    Severity severity = Severity::Error;
    Span span;
    std::string message;
    std::vector<Diagnostic> notes; // attached notes (severity Note)
};

class Diagnostics {
  public:
    // Stops recording after this many errors (the rest are counted, not kept).
    static constexpr size_t kMaxErrors = 50;

    Diagnostic& error(Span span, std::string message);
    Diagnostic& warning(Span span, std::string message);
    // Adds a note to the last diagnostic.
    void note(Span span, std::string message);

    bool has_errors() const { return errors_ > 0; }
    size_t error_count() const { return errors_; }
    const std::vector<Diagnostic>& all() const { return list_; }
    void clear() { list_.clear(), errors_ = 0; }

  private:
    std::vector<Diagnostic> list_;
    size_t errors_ = 0;
    Diagnostic dropped_;
};

// Formats one diagnostic (with its notes), ending in a newline.
std::string format_diagnostic(const SourceManager& sm, const Diagnostic& d, bool color = false);
// Formats all of them, plus "N errors generated." when more than one.
std::string format_diagnostics(const SourceManager& sm, const Diagnostics& diags, bool color = false);

// Levenshtein distance, for "did you mean" suggestions.
size_t edit_distance(std::string_view a, std::string_view b);
// The closest candidate to name within a distance that makes sense for its length, or "".
std::string closest_name(std::string_view name, const std::vector<std::string>& candidates);

} // namespace isf
