// The REPL's session: the definitions typed so far, as an ordered list of items that `:save` writes
// as an .isf file.  A new definition replaces the one of the same name (or, for `surface` and the
// settings blocks, of the same kind); a new name is appended.  The items are kept in an order in which
// every value is declared before its uses (isf requires it: REFERENCE 5.7), so that redefining a let in
// terms of one typed later, or the surface in terms of a new let, just works.
#pragma once
#include <string>
#include <vector>

namespace isf::repl {

// One top-level item of the session, as source text.
struct Entry {
    std::string key;  // "value:NAME" (let or param), "fn:NAME", "surface", "camera", "light", "image", "bounds"
    std::string text; // the item's source, with the comments just before it; no trailing newline
    std::string defines;              // the value it defines (let or param NAME), or ""
    std::vector<std::string> uses;    // the identifiers it mentions (an over-approximation of its free names)
};

// Whether text is a whole input: every bracket closed, no comment left open, and it ends in ';' or in
// the '}' of a block (or it is only whitespace and comments).  A REPL reads more lines until it is.
// Text with a lexical error other than an open comment is complete too: no line can mend it.
bool input_complete(const std::string& text);

// Whether a line typed while an input is unfinished is a REPL command (':' and a command's letters)
// rather than more of the input: only a ':' before a type name (`fn f(p\n: vec3)`) continues it.
bool continuation_is_command(const std::string& line);

// Splits source text that parses into its items (lexically: an item starts at its keyword and ends at
// the ';' or '}' that closes it at bracket depth 0).  begin/end are each item's byte range in text.
struct Piece {
    Entry entry;
    size_t begin = 0, end = 0;
};
std::vector<Piece> split_items(const std::string& text);

// An entry made from its source text (key, defines and uses filled in); the text must be one item.
Entry make_entry(const std::string& text);

// cur with add merged in (same key: replaced in place; otherwise appended), then in dependency order:
// stable, each entry after the entries that define the values it uses (a cycle keeps the given order).
std::vector<Entry> merged(const std::vector<Entry>& cur, const std::vector<Entry>& add);
// The entries in dependency order (the same rule).
std::vector<Entry> ordered(std::vector<Entry> entries);

// The session as one source text: each entry on its own lines; begins[i] is where entry i starts.
std::string session_text(const std::vector<Entry>& entries, std::vector<size_t>* begins = nullptr);

// The shortest decimal form of v that reads back as v exactly (isf syntax: a '-' is unary minus).
std::string number_text(double v);

} // namespace isf::repl
