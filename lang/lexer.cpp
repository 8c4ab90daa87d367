#include "lexer.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace isf {

const char* token_name(Tok t) {
    switch (t) {
#define X(name, text)                                                                                  \
    case Tok::name:                                                                                    \
        return text;
        ISF_TOKENS(X)
#undef X
    }
    return "token";
}

namespace {

struct Keyword {
    std::string_view text;
    Tok tok;
};
constexpr Keyword kKeywords[] = {
    {"let", Tok::KwLet},       {"fn", Tok::KwFn},       {"param", Tok::KwParam}, {"surface", Tok::KwSurface},
    {"camera", Tok::KwCamera}, {"light", Tok::KwLight}, {"image", Tok::KwImage}, {"bounds", Tok::KwBounds},
    {"if", Tok::KwIf},         {"then", Tok::KwThen},   {"else", Tok::KwElse},   {"and", Tok::KwAnd},
    {"or", Tok::KwOr},         {"not", Tok::KwNot},
};

bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ident_char(char c) { return is_ident_start(c) || is_digit(c); }

// Length of the valid UTF-8 sequence at s[i], or 0 when it is not valid.
size_t utf8_length(std::string_view s, size_t i) {
    unsigned char c = uint8_t(s[i]);
    size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (n == 0 || i + n > s.size()) return 0;
    for (size_t k = 1; k < n; k++)
        if ((uint8_t(s[i + k]) & 0xC0) != 0x80) return 0;
    if (n == 2 && c < 0xC2) return 0; // overlong
    if (n == 3) {
        unsigned char c1 = uint8_t(s[i + 1]);
        if ((c == 0xE0 && c1 < 0xA0) || (c == 0xED && c1 >= 0xA0)) return 0; // overlong or surrogate
    }
    if (n == 4) {
        unsigned char c1 = uint8_t(s[i + 1]);
        if ((c == 0xF0 && c1 < 0x90) || c > 0xF4 || (c == 0xF4 && c1 >= 0x90)) return 0;
    }
    return n;
}

} // namespace

std::vector<Token> lex(const SourceManager& sm, uint32_t file, Diagnostics& diags) {
    std::string_view s = sm.text(file);
    std::vector<Token> out;
    auto span = [&](size_t b, size_t e) { return Span{file, uint32_t(b), uint32_t(e)}; };

    // Encoding problems are reported once per file (they tend to come in floods), at the first place.
    bool reported_encoding = false;
    for (size_t i = 0; i < s.size();) {
        if (s[i] == '\0') {
            if (!reported_encoding) diags.error(span(i, i + 1), "NUL byte in source file");
            reported_encoding = true;
            i++;
            continue;
        }
        size_t n = utf8_length(s, i);
        if (n == 0) {
            if (!reported_encoding) {
                char buf[64];
                std::snprintf(buf, sizeof buf, "invalid UTF-8 byte 0x%02X in source file", unsigned(uint8_t(s[i])));
                diags.error(span(i, i + 1), buf);
            }
            reported_encoding = true;
            i++;
            continue;
        }
        i += n;
    }
    if (reported_encoding) {
        out.push_back({Tok::End, span(s.size(), s.size()), {}, 0});
        return out;
    }

    size_t i = 0;
    if (s.substr(0, 3) == "\xEF\xBB\xBF") i = 3; // a UTF-8 byte-order mark
    while (true) {
        // whitespace and comments
        while (i < s.size()) {
            char c = s[i];
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
                i++;
            } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
                while (i < s.size() && s[i] != '\n') i++;
            } else if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
                size_t start = i;
                i += 2;
                while (i + 1 < s.size() && !(s[i] == '*' && s[i + 1] == '/')) i++;
                if (i + 1 >= s.size()) {
                    diags.error(span(start, start + 2), "unterminated block comment");
                    i = s.size();
                } else {
                    i += 2;
                }
            } else {
                break;
            }
        }
        if (i >= s.size()) break;
        size_t b = i;
        char c = s[i];
        Token t;
        if (is_digit(c) || (c == '.' && i + 1 < s.size() && is_digit(s[i + 1]))) {
            while (i < s.size() && is_digit(s[i])) i++;
            if (i < s.size() && s[i] == '.' && i + 1 < s.size() && is_digit(s[i + 1])) {
                i++;
                while (i < s.size() && is_digit(s[i])) i++;
            }
            if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
                size_t j = i + 1;
                if (j < s.size() && (s[j] == '+' || s[j] == '-')) j++;
                if (j < s.size() && is_digit(s[j])) {
                    i = j;
                    while (i < s.size() && is_digit(s[i])) i++;
                } else {
                    diags.error(span(b, j), "malformed exponent in number");
                    i = j;
                }
            }
            t.kind = Tok::Number;
            std::string_view digits = s.substr(b, i - b);
            double v = 0;
            auto res = std::from_chars(digits.data(), digits.data() + digits.size(), v);
            if (res.ec == std::errc::result_out_of_range) {
                // from_chars reports both overflow and underflow; only overflow is an error.  Tell
                // them apart by the decimal exponent of the leading non-zero digit (overflow: >= 308,
                // underflow: <= -308), not by the sign of the written exponent: 0.000...01 and
                // 0.000...01e+5 underflow too.
                size_t epos = digits.find_first_of("eE");
                std::string_view mant = digits.substr(0, epos);
                long long exp10 = 0;
                if (epos != std::string_view::npos) {
                    size_t j = epos + 1;
                    bool neg = j < digits.size() && digits[j] == '-';
                    if (j < digits.size() && (digits[j] == '+' || digits[j] == '-')) j++;
                    for (; j < digits.size(); j++) exp10 = std::min(exp10 * 10 + (digits[j] - '0'), 1000000000LL);
                    if (neg) exp10 = -exp10;
                }
                size_t dot = mant.find('.');
                long long int_digits = (long long)(dot == std::string_view::npos ? mant.size() : dot);
                long long leading_zeros = 0;
                bool nonzero_mantissa = false;
                for (char ch : mant) {
                    if (ch == '.') continue;
                    if (ch != '0') {
                        nonzero_mantissa = true;
                        break;
                    }
                    leading_zeros++;
                }
                if (nonzero_mantissa && int_digits - 1 - leading_zeros + exp10 > 0) {
                    diags.error(span(b, i), "number is too large for a double (the largest is about 1.8e308)");
                    v = 0;
                } else {
                    v = 0; // underflows to zero
                }
            }
            if (i < s.size() && is_ident_start(s[i])) {
                size_t e = i;
                while (e < s.size() && is_ident_char(s[e])) e++;
                diags.error(span(b, e), "invalid number '" + std::string(s.substr(b, e - b)) + "'");
                i = e;
            }
            t.number = v;
        } else if (is_ident_start(c)) {
            while (i < s.size() && is_ident_char(s[i])) i++;
            t.kind = Tok::Ident;
            std::string_view w = s.substr(b, i - b);
            for (const Keyword& k : kKeywords)
                if (k.text == w) t.kind = k.tok;
        } else {
            i++;
            auto two = [&](char next, Tok yes, Tok no) {
                if (i < s.size() && s[i] == next) {
                    i++;
                    return yes;
                }
                return no;
            };
            switch (c) {
            case '(': t.kind = Tok::LParen; break;
            case ')': t.kind = Tok::RParen; break;
            case '[': t.kind = Tok::LBracket; break;
            case ']': t.kind = Tok::RBracket; break;
            case '{': t.kind = Tok::LBrace; break;
            case '}': t.kind = Tok::RBrace; break;
            case ',': t.kind = Tok::Comma; break;
            case ';': t.kind = Tok::Semi; break;
            case ':': t.kind = Tok::Colon; break;
            case '.': t.kind = Tok::Dot; break;
            case '+': t.kind = Tok::Plus; break;
            case '-': t.kind = Tok::Minus; break;
            case '*': t.kind = Tok::Star; break;
            case '/': t.kind = Tok::Slash; break;
            case '^': t.kind = Tok::Caret; break;
            case '<': t.kind = two('=', Tok::Le, Tok::Lt); break;
            case '>': t.kind = two('=', Tok::Ge, Tok::Gt); break;
            case '=': t.kind = two('=', Tok::EqEq, Tok::Assign); break;
            case '!':
                t.kind = two('=', Tok::NotEq, Tok::Error);
                if (t.kind == Tok::Error) diags.error(span(b, i), "unexpected character '!' (use 'not' for negation)");
                break;
            default: {
                // a whole UTF-8 character
                size_t n = utf8_length(s, b);
                i = b + (n ? n : 1);
                std::string ch(s.substr(b, i - b));
                if (uint8_t(c) < 0x20 || c == 0x7f) {
                    char buf[32];
                    std::snprintf(buf, sizeof buf, "0x%02X", unsigned(uint8_t(c)));
                    ch = buf;
                }
                diags.error(span(b, i), "unexpected character '" + ch + "'");
                t.kind = Tok::Error;
            }
            }
        }
        t.span = span(b, i);
        t.text = s.substr(b, i - b);
        // Tok::Error tokens stay in the stream (already reported): the parser stops at them quietly
        // instead of reporting a second error about the token after them.
        out.push_back(t);
    }
    out.push_back({Tok::End, span(s.size(), s.size()), {}, 0});
    return out;
}

} // namespace isf
