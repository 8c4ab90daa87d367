// The lexer: UTF-8 source text to tokens.  Comments are `// ...` and `/* ... */`.
#pragma once
#include "diagnostics.hpp"

#include <string_view>
#include <vector>

namespace isf {

#define ISF_TOKENS(X)                                                                                  \
    X(End, "end of file")                                                                          \
    X(Number, "number")                                                                            \
    X(Ident, "identifier")                                                                         \
    X(KwLet, "'let'")                                                                              \
    X(KwFn, "'fn'")                                                                                \
    X(KwParam, "'param'")                                                                          \
    X(KwSurface, "'surface'")                                                                      \
    X(KwCamera, "'camera'")                                                                        \
    X(KwLight, "'light'")                                                                          \
    X(KwImage, "'image'")                                                                          \
    X(KwBounds, "'bounds'")                                                                        \
    X(KwIf, "'if'")                                                                                \
    X(KwThen, "'then'")                                                                            \
    X(KwElse, "'else'")                                                                            \
    X(KwAnd, "'and'")                                                                              \
    X(KwOr, "'or'")                                                                                \
    X(KwNot, "'not'")                                                                              \
    X(LParen, "'('")                                                                               \
    X(RParen, "')'")                                                                               \
    X(LBracket, "'['")                                                                             \
    X(RBracket, "']'")                                                                             \
    X(LBrace, "'{'")                                                                               \
    X(RBrace, "'}'")                                                                               \
    X(Comma, "','")                                                                                \
    X(Semi, "';'")                                                                                 \
    X(Colon, "':'")                                                                                \
    X(Dot, "'.'")                                                                                  \
    X(Assign, "'='")                                                                               \
    X(Plus, "'+'")                                                                                 \
    X(Minus, "'-'")                                                                                \
    X(Star, "'*'")                                                                                 \
    X(Slash, "'/'")                                                                                \
    X(Caret, "'^'")                                                                                \
    X(Lt, "'<'")                                                                                   \
    X(Le, "'<='")                                                                                  \
    X(Gt, "'>'")                                                                                   \
    X(Ge, "'>='")                                                                                  \
    X(EqEq, "'=='")                                                                                \
    X(NotEq, "'!='")                                                                               \
    X(Error, "invalid token")

enum class Tok {
#define X(name, text) name,
    ISF_TOKENS(X)
#undef X
};

const char* token_name(Tok t);

struct Token {
    Tok kind = Tok::End;
    Span span;
    std::string_view text; // the token's characters
    double number = 0;     // Tok::Number
};

// Splits the file into tokens (always ending in Tok::End).  Lexical errors (invalid UTF-8, NUL
// bytes, stray characters, unterminated comments, out-of-range numbers) go to diags.
std::vector<Token> lex(const SourceManager& sm, uint32_t file, Diagnostics& diags);

} // namespace isf
