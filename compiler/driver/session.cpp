#include "session.hpp"

#include "lang/lexer.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>

namespace isf::repl {

namespace {

struct Lexed {
    SourceManager sm;
    Diagnostics diags;
    std::vector<Token> toks;
    explicit Lexed(const std::string& text) {
        uint32_t f = sm.add("<input>", text);
        toks = lex(sm, f, diags);
    }
};

bool opens(Tok t) { return t == Tok::LParen || t == Tok::LBracket || t == Tok::LBrace; }
bool closes(Tok t) { return t == Tok::RParen || t == Tok::RBracket || t == Tok::RBrace; }
bool item_keyword(Tok t) {
    return t == Tok::KwLet || t == Tok::KwFn || t == Tok::KwParam || t == Tok::KwSurface || t == Tok::KwCamera ||
           t == Tok::KwLight || t == Tok::KwImage || t == Tok::KwBounds;
}

std::string trim_right(std::string s) {
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n' || s.back() == '\r')) s.pop_back();
    return s;
}

} // namespace

bool input_complete(const std::string& text) {
    Lexed L(text);
    // A comment left open may still close.  Any other lexical error (a character the language does not
    // have, a malformed number) no further line can mend: the input ends at once, and its errors show.
    bool open_comment = false;
    for (const Diagnostic& d : L.diags.all()) {
        if (d.message.find("unterminated") != std::string::npos) open_comment = true;
        else return true;
    }
    if (open_comment) return false;
    int depth = 0;
    Tok last = Tok::End;
    for (const Token& t : L.toks) {
        if (t.kind == Tok::End) break;
        if (opens(t.kind)) depth++;
        if (closes(t.kind)) depth--;
        last = t.kind;
    }
    if (last == Tok::End) return true; // only whitespace and comments
    return depth <= 0 && (last == Tok::Semi || last == Tok::RBrace);
}

bool continuation_is_command(const std::string& line) {
    size_t i = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) i++;
    if (i + 1 >= line.size() || line[i] != ':' || !std::isalpha(static_cast<unsigned char>(line[i + 1]))) return false;
    size_t j = i + 1;
    while (j < line.size() && (std::isalnum(static_cast<unsigned char>(line[j])) || line[j] == '_')) j++;
    std::string word = line.substr(i + 1, j - i - 1);
    return word != "scalar" && word != "vec3";
}

Entry make_entry(const std::string& text) {
    Entry e;
    e.text = trim_right(text);
    Lexed L(e.text);
    const auto& t = L.toks;
    size_t i = 0;
    while (i < t.size() && t[i].kind != Tok::End && !item_keyword(t[i].kind)) i++;
    if (i < t.size() && t[i].kind != Tok::End) {
        Tok k = t[i].kind;
        bool named = i + 1 < t.size() && t[i + 1].kind == Tok::Ident;
        std::string name = named ? std::string(t[i + 1].text) : "";
        switch (k) {
        case Tok::KwLet:
        case Tok::KwParam:
            e.key = "value:" + name;
            e.defines = name;
            break;
        case Tok::KwFn: e.key = "fn:" + name; break;
        case Tok::KwSurface: e.key = "surface"; break;
        case Tok::KwCamera: e.key = "camera"; break;
        case Tok::KwLight: e.key = "light"; break;
        case Tok::KwImage: e.key = "image"; break;
        case Tok::KwBounds: e.key = "bounds"; break;
        default: break;
        }
    }
    std::set<std::string> seen;
    for (size_t j = 0; j < t.size(); j++) {
        if (t[j].kind != Tok::Ident) continue;
        if (j > 0 && t[j - 1].kind == Tok::Dot) continue; // a component, p.x
        std::string s(t[j].text);
        if (seen.insert(s).second) e.uses.push_back(s);
    }
    return e;
}

std::vector<Piece> split_items(const std::string& text) {
    Lexed L(text);
    std::vector<Piece> out;
    size_t prev_end = 0; // the end of the previous item: the comments after it belong to the next one
    size_t i = 0;
    const auto& t = L.toks;
    while (i < t.size() && t[i].kind != Tok::End) {
        if (!item_keyword(t[i].kind)) { // (input that parses has none: items only)
            i++;
            continue;
        }
        bool block = t[i].kind == Tok::KwCamera || t[i].kind == Tok::KwLight || t[i].kind == Tok::KwImage ||
                     t[i].kind == Tok::KwBounds;
        int depth = 0;
        size_t j = i;
        size_t end = t[i].span.end;
        for (; j < t.size() && t[j].kind != Tok::End; j++) {
            Tok k = t[j].kind;
            if (opens(k)) depth++;
            if (closes(k)) depth--;
            end = t[j].span.end;
            if (depth == 0 && k == Tok::Semi) break;
            // a block ends at its closing brace: a settings block, or a function's block body (at depth 0
            // after a '}' with no '=' before the body)
            if (depth == 0 && k == Tok::RBrace) {
                bool fn_block = false;
                if (t[i].kind == Tok::KwFn) {
                    // fn NAME ( ... ) { ... }: the brace closes the body unless the body is `= expr;`
                    size_t q = i;
                    int d = 0;
                    for (; q < j; q++) {
                        if (opens(t[q].kind)) d++;
                        if (closes(t[q].kind)) d--;
                        if (d == 0 && t[q].kind == Tok::RParen) break;
                    }
                    fn_block = q + 1 < t.size() && t[q + 1].kind == Tok::LBrace;
                }
                if (block || fn_block) break;
            }
        }
        // leading comments: from the end of the previous item, skipping the blank lines before them
        size_t begin = prev_end;
        while (begin < t[i].span.begin && (text[begin] == '\n' || text[begin] == '\r' || text[begin] == ' ' || text[begin] == '\t'))
            begin++;
        Piece p;
        p.entry = make_entry(text.substr(begin, end - begin));
        p.begin = begin;
        p.end = end;
        out.push_back(std::move(p));
        prev_end = end;
        i = j + 1;
    }
    return out;
}

std::vector<Entry> ordered(std::vector<Entry> entries) {
    size_t n = entries.size();
    std::vector<std::vector<size_t>> deps(n);
    for (size_t a = 0; a < n; a++)
        for (size_t b = 0; b < n; b++) {
            if (a == b || entries[b].defines.empty()) continue;
            for (const std::string& u : entries[a].uses)
                if (u == entries[b].defines) {
                    deps[a].push_back(b);
                    break;
                }
        }
    std::vector<bool> placed(n, false);
    std::vector<Entry> out;
    out.reserve(n);
    while (out.size() < n) {
        size_t pick = n;
        for (size_t a = 0; a < n && pick == n; a++) {
            if (placed[a]) continue;
            bool ready = true;
            for (size_t b : deps[a]) ready = ready && placed[b];
            if (ready) pick = a;
        }
        if (pick == n) // a cycle (or names that only look like one): keep the given order
            for (size_t a = 0; a < n && pick == n; a++)
                if (!placed[a]) pick = a;
        placed[pick] = true;
        out.push_back(std::move(entries[pick]));
    }
    return out;
}

std::vector<Entry> merged(const std::vector<Entry>& cur, const std::vector<Entry>& add) {
    std::vector<Entry> out = cur;
    for (const Entry& e : add) {
        bool replaced = false;
        for (Entry& o : out)
            if (!e.key.empty() && o.key == e.key) {
                o = e;
                replaced = true;
                break;
            }
        if (!replaced) out.push_back(e);
    }
    return ordered(std::move(out));
}

std::string session_text(const std::vector<Entry>& entries, std::vector<size_t>* begins) {
    std::string s;
    if (begins) begins->clear();
    for (const Entry& e : entries) {
        if (begins) begins->push_back(s.size());
        s += e.text;
        s += "\n";
    }
    return s;
}

std::string number_text(double v) {
    char buf[64];
    if (v == std::floor(v) && std::fabs(v) < 1e15) { // a whole number, written as one
        std::snprintf(buf, sizeof buf, "%.0f", v);
        return std::string(buf) == "-0" ? "0" : buf;
    }
    for (int prec = 1; prec <= 17; prec++) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    std::string s = buf;
    if (s == "-0") s = "0"; // (-0 is not a number in isf; settings and params treat it as 0)
    return s;
}

} // namespace isf::repl
