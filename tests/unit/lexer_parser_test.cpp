// The lexer and the parser: tokens, precedence and associativity, the shapes of every construct,
// spans and line:col, error recovery, and the nesting limit.
#include <catch2/catch.hpp>

#include "support.hpp"

#include "lang/lexer.hpp"
#include "lang/parser.hpp"

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

using namespace isf;
using isf::test::repeat;

namespace {

// Lexes (or parses) one file; the SourceManager lives as long as the tokens that point into it.
struct Unit {
    SourceManager sm;
    Diagnostics diags;
    uint32_t file = 0;
    std::vector<Token> toks;
    Program prog;
};

std::unique_ptr<Unit> lex_text(const std::string& text) {
    auto u = std::make_unique<Unit>();
    u->file = u->sm.add("t.isf", text);
    u->toks = lex(u->sm, u->file, u->diags);
    return u;
}

std::unique_ptr<Unit> parse_text(const std::string& text, ParseLimits limits = {}) {
    auto u = std::make_unique<Unit>();
    u->file = u->sm.add("t.isf", text);
    u->prog = parse(u->sm, u->file, u->diags, limits);
    return u;
}

std::vector<Tok> kinds(const std::vector<Token>& toks) {
    std::vector<Tok> k;
    for (const Token& t : toks) k.push_back(t.kind);
    return k;
}

std::string messages(const Unit& u) {
    std::string s;
    for (const Diagnostic& d : u.diags.all()) s += d.message + "\n";
    return s;
}

std::string num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// A compact S-expression of an expression tree: the shape the parser built.
std::string sx(const Expr& e) {
    auto args = [&](size_t from = 0) {
        std::string s;
        for (size_t i = from; i < e.args.size(); i++) s += " " + sx(*e.args[i]);
        return s;
    };
    switch (e.kind) {
    case Expr::Kind::Number: return num(e.number);
    case Expr::Kind::Name: return e.name;
    case Expr::Kind::Vector: return "[" + sx(*e.args[0]) + " " + sx(*e.args[1]) + " " + sx(*e.args[2]) + "]";
    case Expr::Kind::Unary: return std::string("(") + (e.uop == UnaryOp::Neg ? "neg" : "not") + args() + ")";
    case Expr::Kind::Binary: return std::string("(") + binary_op_text(e.bop) + args() + ")";
    case Expr::Kind::Call: return "(" + e.name + args() + ")";
    case Expr::Kind::Member: return "(." + e.name + " " + sx(*e.args[0]) + ")";
    case Expr::Kind::If: return "(if" + args() + ")";
    case Expr::Kind::Block: {
        std::string s = "{";
        for (const LetDecl& l : e.lets) s += "(let " + l.name + " " + sx(*l.value) + ") ";
        return s + sx(*e.args[0]) + "}";
    }
    }
    return "?";
}

// The tree of `surface = SRC;`, or "ERROR: messages".
std::string tree(const std::string& src) {
    auto u = parse_text("surface = " + src + ";");
    if (u->diags.has_errors()) return "ERROR: " + messages(*u);
    REQUIRE(u->prog.items.size() == 1);
    return sx(*std::get<SurfaceDecl>(u->prog.items[0]).value);
}

std::string first_error(const std::string& src) {
    auto u = parse_text(src);
    return u->diags.all().empty() ? std::string() : u->diags.all()[0].message;
}

std::string text_of(const Unit& u, Span s) { return u.sm.text(u.file).substr(s.begin, s.end - s.begin); }

} // namespace

// ------------------------------------------------------------------------------------------------
// Lexer

TEST_CASE("lexer: numbers", "[unit][lexer]") {
    struct Case {
        const char* text;
        double value;
    };
    const Case cases[] = {{"1", 1},      {"1.5", 1.5},       {".5", 0.5},  {"1e3", 1000}, {"1E3", 1000},
                          {"1e+3", 1000}, {"1.5e-3", 1.5e-3}, {"0", 0},     {"007", 7},    {"123456789", 123456789},
                          {"2.5E2", 250}, {"0.125", 0.125},   {"1e308", 1e308}};
    for (const Case& c : cases) {
        INFO(c.text);
        auto u = lex_text(c.text);
        CHECK_FALSE(u->diags.has_errors());
        REQUIRE(u->toks.size() == 2);
        CHECK(u->toks[0].kind == Tok::Number);
        CHECK(u->toks[0].number == c.value);
        CHECK(u->toks[0].text == c.text);
        CHECK(u->toks[1].kind == Tok::End);
    }
}

TEST_CASE("lexer: out-of-range numbers: underflow is 0, overflow is an error", "[unit][lexer]") {
    for (const char* tiny : {"1e-400", "2.5e-500", "0.1e-330"}) {
        INFO(tiny);
        auto u = lex_text(tiny);
        CHECK_FALSE(u->diags.has_errors());
        REQUIRE(u->toks.size() == 2);
        CHECK(u->toks[0].kind == Tok::Number);
        CHECK(u->toks[0].number == 0);
    }
    // 400 zeros after the point, no exponent at all (or a positive one): still an underflow
    std::string zeros(400, '0');
    for (std::string tiny : {"0." + zeros + "1", "0." + zeros + "1e+10"}) {
        auto u = lex_text(tiny);
        CHECK(messages(*u) == "");
        CHECK(u->toks[0].kind == Tok::Number);
        CHECK(u->toks[0].number == 0);
    }
    // a subnormal is representable and kept
    {
        auto u = lex_text("1e-310");
        CHECK_FALSE(u->diags.has_errors());
        CHECK(u->toks[0].number > 0);
        CHECK(u->toks[0].number < 1e-300);
    }
    for (std::string big : {std::string("1e400"), std::string("1.8e308"), std::string(400, '9'), std::string("1e99999999999999999999")}) {
        INFO(big);
        auto u = lex_text(big);
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message.find("too large") != std::string::npos);
        CHECK(u->diags.all()[0].span.begin == 0);
        CHECK(u->diags.all()[0].span.end == big.size());
    }
    // zero with a huge exponent is just zero
    auto z = lex_text("0e999");
    CHECK_FALSE(z->diags.has_errors());
    CHECK(z->toks[0].number == 0);
}

TEST_CASE("lexer: malformed numbers", "[unit][lexer]") {
    CHECK(first_error("surface = 1e;") == "malformed exponent in number");
    CHECK(first_error("surface = 1e+;") == "malformed exponent in number");
    CHECK(first_error("surface = 2x;") == "invalid number '2x'");
    CHECK(first_error("surface = 1e3x;") == "invalid number '1e3x'");
    // "1." is the number 1 and a '.'
    auto u = lex_text("1.");
    CHECK(kinds(u->toks) == std::vector<Tok>{Tok::Number, Tok::Dot, Tok::End});
    // "1.5.5" is 1.5 and .5
    auto v = lex_text("1.5.5");
    REQUIRE(kinds(v->toks) == std::vector<Tok>{Tok::Number, Tok::Number, Tok::End});
    CHECK(v->toks[0].number == 1.5);
    CHECK(v->toks[1].number == 0.5);
}

TEST_CASE("lexer: identifiers and keywords", "[unit][lexer]") {
    auto u = lex_text("let fn param surface camera light image bounds if then else and or not");
    CHECK(kinds(u->toks) == std::vector<Tok>{Tok::KwLet, Tok::KwFn, Tok::KwParam, Tok::KwSurface, Tok::KwCamera,
                                             Tok::KwLight, Tok::KwImage, Tok::KwBounds, Tok::KwIf, Tok::KwThen,
                                             Tok::KwElse, Tok::KwAnd, Tok::KwOr, Tok::KwNot, Tok::End});
    CHECK_FALSE(u->diags.has_errors());

    // near-keywords, case, digits and underscores are identifiers
    auto v = lex_text("letter Let _x a1 x_2 scalar vec3 sphere iff notx p x y z");
    std::vector<std::string> names;
    for (const Token& t : v->toks) {
        if (t.kind == Tok::End) break;
        CHECK(t.kind == Tok::Ident);
        names.emplace_back(t.text);
    }
    CHECK(names == std::vector<std::string>{"letter", "Let", "_x", "a1", "x_2", "scalar", "vec3", "sphere", "iff",
                                            "notx", "p", "x", "y", "z"});
    CHECK_FALSE(v->diags.has_errors());
}

TEST_CASE("lexer: comments and whitespace", "[unit][lexer]") {
    auto u = lex_text("a // line comment ) ] }\n b /* block\n comment * / */ c/**/d\t\r\n\f\ve //");
    std::vector<std::string> names;
    for (const Token& t : u->toks)
        if (t.kind == Tok::Ident) names.emplace_back(t.text);
    CHECK(names == std::vector<std::string>{"a", "b", "c", "d", "e"});
    CHECK(kinds(u->toks).size() == 6);
    CHECK_FALSE(u->diags.has_errors());

    // block comments do not nest: the first */ ends it
    auto v = lex_text("/* a /* b */ c");
    CHECK(kinds(v->toks) == std::vector<Tok>{Tok::Ident, Tok::End});
    CHECK(v->toks[0].text == "c");

    // a '/' alone is division, not a comment
    auto w = lex_text("a/b");
    CHECK(kinds(w->toks) == std::vector<Tok>{Tok::Ident, Tok::Slash, Tok::Ident, Tok::End});

    for (const char* bad : {"a /* never closed", "/*", "/*/", "x /* * /"}) {
        INFO(bad);
        auto e = lex_text(bad);
        REQUIRE(e->diags.error_count() == 1);
        CHECK(e->diags.all()[0].message == "unterminated block comment");
        CHECK(e->toks.back().kind == Tok::End);
    }
    // the error points at the opening /*
    auto e = lex_text("a\n  /* open");
    REQUIRE(e->diags.error_count() == 1);
    LineCol lc = e->sm.line_col(e->file, e->diags.all()[0].span.begin);
    CHECK(lc.line == 2);
    CHECK(lc.col == 3);
}

TEST_CASE("lexer: every operator and punctuation", "[unit][lexer]") {
    auto u = lex_text("( ) [ ] { } , ; : . = + - * / ^ < <= > >= == !=");
    CHECK(kinds(u->toks) == std::vector<Tok>{Tok::LParen, Tok::RParen, Tok::LBracket, Tok::RBracket, Tok::LBrace,
                                             Tok::RBrace, Tok::Comma, Tok::Semi, Tok::Colon, Tok::Dot, Tok::Assign,
                                             Tok::Plus, Tok::Minus, Tok::Star, Tok::Slash, Tok::Caret, Tok::Lt,
                                             Tok::Le, Tok::Gt, Tok::Ge, Tok::EqEq, Tok::NotEq, Tok::End});
    CHECK_FALSE(u->diags.has_errors());
    // maximal munch, without spaces
    auto v = lex_text("a<=b<c>=d>e==f!=g=h<==");
    CHECK(kinds(v->toks) == std::vector<Tok>{Tok::Ident, Tok::Le, Tok::Ident, Tok::Lt, Tok::Ident, Tok::Ge,
                                             Tok::Ident, Tok::Gt, Tok::Ident, Tok::EqEq, Tok::Ident, Tok::NotEq,
                                             Tok::Ident, Tok::Assign, Tok::Ident, Tok::Le, Tok::Assign, Tok::End});
    CHECK_FALSE(v->diags.has_errors());
    // token texts and spans
    auto w = lex_text("  <=  x");
    REQUIRE(w->toks.size() == 3);
    CHECK(w->toks[0].text == "<=");
    CHECK(w->toks[0].span.begin == 2);
    CHECK(w->toks[0].span.end == 4);
    CHECK(w->toks[1].span.begin == 6);
    CHECK(w->toks[2].span.begin == 7); // End: at the end of the file
}

TEST_CASE("lexer: stray characters, '!', encoding errors", "[unit][lexer]") {
    {
        auto u = lex_text("a ! b");
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message == "unexpected character '!' (use 'not' for negation)");
        CHECK(u->diags.all()[0].span.begin == 2);
    }
    {
        auto u = lex_text("a $ b # c");
        REQUIRE(u->diags.error_count() == 2);
        CHECK(u->diags.all()[0].message == "unexpected character '$'");
        CHECK(u->diags.all()[1].message == "unexpected character '#'");
        // the identifiers around them are still tokens
        size_t idents = 0;
        for (const Token& t : u->toks) idents += t.kind == Tok::Ident;
        CHECK(idents == 3);
    }
    {
        auto u = lex_text("a \xC3\xA9 b"); // é, a whole character
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message == "unexpected character '\xC3\xA9'");
        CHECK(u->diags.all()[0].span.end - u->diags.all()[0].span.begin == 2);
    }
    {
        auto u = lex_text(std::string("a \x01 b"));
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message == "unexpected character '0x01'");
    }
    {
        auto u = lex_text(std::string("a\0b\0c", 5));
        REQUIRE(u->diags.error_count() == 1); // once per file
        CHECK(u->diags.all()[0].message == "NUL byte in source file");
        CHECK(u->diags.all()[0].span.begin == 1);
        CHECK(kinds(u->toks) == std::vector<Tok>{Tok::End});
    }
    {
        auto u = lex_text("surface = x; // \xFF\xFE in a comment");
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message == "invalid UTF-8 byte 0xFF in source file");
        CHECK(u->diags.all()[0].span.begin == 16);
    }
    for (const char* bad : {"\xC0\xAF", "\xED\xA0\x80", "\xF5\x80\x80\x80", "\xE2\x82", "\x80"}) {
        auto u = lex_text(std::string("x ") + bad);
        CHECK(u->diags.error_count() == 1);
    }
    // valid multi-byte characters in comments are fine
    auto ok = lex_text("// \xC3\xA9 \xE2\x82\xAC \xF0\x9F\x98\x80\nx");
    CHECK_FALSE(ok->diags.has_errors());
    CHECK(kinds(ok->toks) == std::vector<Tok>{Tok::Ident, Tok::End});
}

// ------------------------------------------------------------------------------------------------
// Parser: expressions

TEST_CASE("parser: precedence and associativity", "[unit][parser]") {
    CHECK(tree("1 + 2 * 3") == "(+ 1 (* 2 3))");
    CHECK(tree("1 * 2 + 3") == "(+ (* 1 2) 3)");
    CHECK(tree("1 - 2 - 3") == "(- (- 1 2) 3)");
    CHECK(tree("8 / 4 / 2") == "(/ (/ 8 4) 2)");
    CHECK(tree("8 / 4 * 2") == "(* (/ 8 4) 2)");
    CHECK(tree("(1 + 2) * 3") == "(* (+ 1 2) 3)");
    // power: tighter than unary minus on its left, right-associative, takes a unary on its right
    CHECK(tree("-x^2") == "(neg (^ x 2))");
    CHECK(tree("a^b^c") == "(^ a (^ b c))");
    CHECK(tree("2^-1") == "(^ 2 (neg 1))");
    CHECK(tree("2^-x^2") == "(^ 2 (neg (^ x 2)))");
    CHECK(tree("a * b ^ c") == "(* a (^ b c))");
    CHECK(tree("(a^b)^c") == "(^ (^ a b) c)");
    CHECK(tree("--x") == "(neg (neg x))");
    CHECK(tree("x - -y") == "(- x (neg y))");
    CHECK(tree("-a * b") == "(* (neg a) b)");
    // member access binds tightest
    CHECK(tree("-p.x^2") == "(neg (^ (.x p) 2))");
    CHECK(tree("p.x * q.y") == "(* (.x p) (.y q))");
    CHECK(tree("f(x).y") == "(.y (f x))");
    // comparisons below arithmetic, then not, and, or
    CHECK(tree("a + 1 < b * 2") == "(< (+ a 1) (* b 2))");
    CHECK(tree("a < b and c >= d or not e == f") == "(or (and (< a b) (>= c d)) (not (== e f)))");
    CHECK(tree("a or b and c") == "(or a (and b c))");
    CHECK(tree("a and b and c") == "(and (and a b) c)");
    CHECK(tree("a or b or c") == "(or (or a b) c)");
    CHECK(tree("not a < b") == "(not (< a b))");
    CHECK(tree("not not a") == "(not (not a))");
    CHECK(tree("a != b") == "(!= a b)");
    CHECK(tree("a <= b") == "(<= a b)");
    CHECK(tree("a > b") == "(> a b)");
}

TEST_CASE("parser: comparisons do not chain", "[unit][parser]") {
    for (const char* src : {"1 < 2 < 3", "a == b == c", "a < b > c", "a <= b != c"}) {
        INFO(src);
        auto u = parse_text(std::string("surface = ") + src + ";");
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message == "comparisons do not chain: write 'a < b and b < c'");
    }
    // parenthesised, it parses (the type error comes later)
    CHECK(tree("(1 < 2) == 3") == "(== (< 1 2) 3)");
}

TEST_CASE("parser: if extends as far right as possible", "[unit][parser]") {
    CHECK(tree("if c then a else b + 1") == "(if c a (+ b 1))");
    CHECK(tree("1 + if c then a else b * 2") == "(+ 1 (if c a (* b 2)))");
    CHECK(tree("if a < b then 1 else if c then 2 else 3") == "(if (< a b) 1 (if c 2 3))");
    CHECK(tree("if if a then b else c then d else e") == "(if (if a b c) d e)");
    CHECK(tree("(if c then a else b) + 1") == "(+ (if c a b) 1)");
    CHECK(tree("if c then a + 1 else b") == "(if c (+ a 1) b)");
    CHECK(first_error("surface = if x < 0 then 1;") == "expected 'else' ('if' always needs an 'else' branch), found ';'");
    CHECK(first_error("surface = if x < 0 1 else 2;") == "expected 'then' after the condition of 'if', found '1'");
}

TEST_CASE("parser: vector literals, calls, member access, blocks", "[unit][parser]") {
    CHECK(tree("[1, x, y + 2]") == "[1 x (+ y 2)]");
    CHECK(tree("[1, 2, 3].y") == "(.y [1 2 3])");
    CHECK(tree("[[1, 2, 3].x, 0, 0]") == "[(.x [1 2 3]) 0 0]");
    CHECK(tree("f()") == "(f)");
    CHECK(tree("f(1, g(2), h(x, y))") == "(f 1 (g 2) (h x y))");
    CHECK(tree("p.x.y") == "(.y (.x p))");
    CHECK(tree("p.w") == "(.w p)"); // the component is checked by name resolution
    CHECK(tree("{ x }") == "{x}");
    CHECK(tree("{ let a = 1; let b = a * 2; a + b }") == "{(let a 1) (let b (* a 2)) (+ a b)}");
    CHECK(tree("{ let a = { let b = 1; b }; a } * 2") == "(* {(let a {(let b 1) b}) a} 2)");

    CHECK(first_error("surface = [1, 2];") == "a vector literal has three components: expected ',', found ']'");
    CHECK(first_error("surface = [1, 2, 3, 4];") == "a vector literal has three components, not more");
    CHECK(first_error("surface = [];") == "expected an expression, found ']'");
    CHECK(first_error("surface = f(1, 2;") == "expected ')' to close the call of 'f', found ';'");
    CHECK(first_error("surface = f(1,);") == "expected an expression, found ')'");
    CHECK(first_error("surface = (x + 1;") == "expected ')' to close '(', found ';'");
    CHECK(first_error("surface = p.;") == "expected identifier (a component 'x', 'y' or 'z') after '.', found ';'");
    CHECK(first_error("surface = { };") == "a block must end with an expression (its value)");
    CHECK(first_error("surface = { let a = 1; };") == "a block must end with an expression (its value)");
    CHECK(first_error("surface = { let a = 1; a a };") ==
          "expected '}' to close the block (a block holds 'let's and then one expression), found 'a'");
    CHECK(first_error("surface = +x;") == "unary '+' is not supported");
    CHECK(first_error("surface = x +;") == "expected an expression, found ';'");
}

// ------------------------------------------------------------------------------------------------
// Parser: items

TEST_CASE("parser: let, param, surface", "[unit][parser]") {
    auto u = parse_text("let a = 1 + 2;\nparam r = 0.5;\nsurface = length(p) - r;");
    REQUIRE_FALSE(u->diags.has_errors());
    REQUIRE(u->prog.items.size() == 3);
    const auto& l = std::get<LetDecl>(u->prog.items[0]);
    CHECK(l.name == "a");
    CHECK(sx(*l.value) == "(+ 1 2)");
    CHECK(text_of(*u, l.name_span) == "a");
    CHECK(text_of(*u, l.span) == "let a = 1 + 2");
    const auto& pd = std::get<ParamDecl>(u->prog.items[1]);
    CHECK(pd.name == "r");
    CHECK(sx(*pd.value) == "0.5");
    const auto& s = std::get<SurfaceDecl>(u->prog.items[2]);
    CHECK(sx(*s.value) == "(- (length p) r)");

    CHECK(first_error("let = 3;") == "expected identifier after 'let', found '='");
    CHECK(first_error("let a 3;") == "expected '=' after the name of the binding, found '3'");
    CHECK(first_error("let a = 3") == "expected ';' after the value of 'let', found end of file");
    CHECK(first_error("let fn = 3;") == "expected identifier after 'let', found 'fn'");
    CHECK(first_error("param r;") == "expected '=' after the name of the param (a param needs a default value), found ';'");
    CHECK(first_error("param = 1;") == "expected identifier after 'param', found '='");
    CHECK(first_error("surface x;") == "expected '=' after 'surface', found 'x'");
    CHECK(first_error("surface = ;") == "expected an expression, found ';'");
    CHECK(first_error("surface = x") == "expected ';' after the surface expression, found end of file");
    CHECK(first_error("x = 1;") == "expected a declaration ('let', 'fn', 'param', 'surface', 'camera', 'light', "
                                   "'image' or 'bounds'), found 'x'");
}

TEST_CASE("parser: fn declarations in both forms, with annotations", "[unit][parser]") {
    auto u = parse_text("fn f(a, b: vec3, c: scalar) = a * b.x + c;\n"
                        "fn g() { let t = 1; let s = t + 1; s * t }\n"
                        "fn h(q: vec3) = q;");
    REQUIRE_FALSE(u->diags.has_errors());
    REQUIRE(u->prog.items.size() == 3);
    const auto& f = std::get<FnDecl>(u->prog.items[0]);
    CHECK(f.name == "f");
    REQUIRE(f.params.size() == 3);
    CHECK(f.params[0].name == "a");
    CHECK_FALSE(f.params[0].type.has_value());
    CHECK(f.params[1].name == "b");
    CHECK(f.params[1].type == Type::Vec3);
    CHECK(f.params[2].type == Type::Scalar);
    CHECK(text_of(*u, f.params[1].span) == "b");
    CHECK(sx(*f.body) == "(+ (* a (.x b)) c)");
    CHECK(text_of(*u, f.span) == "fn f(a, b: vec3, c: scalar) = a * b.x + c");
    const auto& g = std::get<FnDecl>(u->prog.items[1]);
    CHECK(g.params.empty());
    CHECK(sx(*g.body) == "{(let t 1) (let s (+ t 1)) (* s t)}");
    CHECK(text_of(*u, g.body->span) == "{ let t = 1; let s = t + 1; s * t }");
    const auto& h = std::get<FnDecl>(u->prog.items[2]);
    REQUIRE(h.params.size() == 1);
    CHECK(h.params[0].type == Type::Vec3);

    CHECK(first_error("fn (a) = a;") == "expected identifier after 'fn', found '('");
    CHECK(first_error("fn f a = a;") == "expected '(' after the function name, found 'a'");
    CHECK(first_error("fn f(a,) = a;") == "expected identifier (a parameter name), found ')'");
    CHECK(first_error("fn f(a b) = a;") == "expected ')' after the parameters, found 'b'");
    CHECK(first_error("fn f(a: vec4) = a;") == "unknown type 'vec4' (the types are 'scalar' and 'vec3')");
    CHECK(first_error("fn f(a:) = a;") == "expected identifier (a type: 'scalar' or 'vec3') after ':', found ')'");
    CHECK(first_error("fn f(a) a;") == "expected '=' or '{' after the parameters of a function, found 'a'");
    CHECK(first_error("fn f(a) = a") == "expected ';' after the body of a function, found end of file");
    // a block body needs no ';' (and the block form has no '=')
    auto v = parse_text("fn f(a) { a } fn g(a) { a }");
    CHECK_FALSE(v->diags.has_errors());
    CHECK(v->prog.items.size() == 2);
}

TEST_CASE("parser: settings blocks", "[unit][parser]") {
    auto u = parse_text("camera { eye = [0, 0, -4]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 40; }\n"
                        "light { direction = [1, 1, -1]; color = [1, 1, 1]; ambient = 0.1; }\n"
                        "image { width = 800; height = 600; }\n"
                        "bounds sphere { center = [0, 0, 0]; radius = 2; }\n"
                        "bounds box { min = [-1, -1, -1]; max = [1, 1, 1]; }\n"
                        "camera { }");
    REQUIRE_FALSE(u->diags.has_errors());
    REQUIRE(u->prog.items.size() == 6);
    using K = SettingsBlock::Kind;
    const K want[] = {K::Camera, K::Light, K::Image, K::BoundsSphere, K::BoundsBox, K::Camera};
    const size_t nfields[] = {4, 3, 2, 2, 2, 0};
    for (size_t i = 0; i < 6; i++) {
        const auto& b = std::get<SettingsBlock>(u->prog.items[i]);
        CHECK(b.kind == want[i]);
        CHECK(b.fields.size() == nfields[i]);
    }
    const auto& cam = std::get<SettingsBlock>(u->prog.items[0]);
    CHECK(cam.fields[0].key == "eye");
    CHECK(sx(*cam.fields[0].value) == "[0 0 (neg 4)]");
    CHECK(cam.fields[3].key == "fov");
    CHECK(text_of(*u, cam.fields[3].key_span) == "fov");
    CHECK(text_of(*u, cam.span) == "camera");
    CHECK(text_of(*u, std::get<SettingsBlock>(u->prog.items[3]).span) == "bounds sphere");
    CHECK(settings_name(K::BoundsBox) == std::string("bounds box"));

    CHECK(first_error("bounds cube { radius = 1; }") == "unknown bounds shape 'cube' (use 'sphere' or 'box')");
    CHECK(first_error("bounds { radius = 1; }") == "expected identifier (the shape 'sphere' or 'box') after 'bounds', found '{'");
    CHECK(first_error("camera eye = [0, 0, 1];") == "expected '{' after 'camera', found 'eye'");
    CHECK(first_error("image { width 800; }") == "expected '=' after the setting name, found '800'");
    CHECK(first_error("image { width = 800 }") == "expected ';' after the setting's value, found '}'");
    CHECK(first_error("image { 800; }") == "expected identifier (a setting name), found '800'");
    CHECK(first_error("light { ambient = 0.1;") == "expected '}' to close 'light', found end of file");
}

// ------------------------------------------------------------------------------------------------
// Spans and positions

TEST_CASE("parser: spans of nodes", "[unit][parser]") {
    const std::string src = "let a = 1;\n  surface = foo + bar(2, [3, 4, 5]).y * -q;\n";
    auto u = parse_text(src);
    REQUIRE_FALSE(u->diags.has_errors());
    const Expr& e = *std::get<SurfaceDecl>(u->prog.items[1]).value;
    CHECK(text_of(*u, e.span) == "foo + bar(2, [3, 4, 5]).y * -q");
    REQUIRE(e.kind == Expr::Kind::Binary);
    const Expr& foo = *e.args[0];
    CHECK(text_of(*u, foo.span) == "foo");
    const Expr& mul = *e.args[1];
    CHECK(text_of(*u, mul.span) == "bar(2, [3, 4, 5]).y * -q");
    const Expr& member = *mul.args[0];
    CHECK(text_of(*u, member.span) == "bar(2, [3, 4, 5]).y");
    CHECK(text_of(*u, member.name_span) == "y");
    const Expr& call = *member.args[0];
    CHECK(text_of(*u, call.span) == "bar(2, [3, 4, 5])");
    CHECK(text_of(*u, call.name_span) == "bar");
    CHECK(text_of(*u, call.args[1]->span) == "[3, 4, 5]");
    CHECK(text_of(*u, mul.args[1]->span) == "-q");

    LineCol lc = u->sm.line_col(u->file, call.span.begin);
    CHECK(lc.line == 2);
    CHECK(lc.col == 19);
    lc = u->sm.line_col(u->file, foo.span.begin);
    CHECK(lc.line == 2);
    CHECK(lc.col == 13);
    lc = u->sm.line_col(u->file, std::get<LetDecl>(u->prog.items[0]).name_span.begin);
    CHECK(lc.line == 1);
    CHECK(lc.col == 5);

    auto v = parse_text("surface = if x < 0 then { let t = 1; t } else [1, 2, 3].x;");
    REQUIRE_FALSE(v->diags.has_errors());
    const Expr& iff = *std::get<SurfaceDecl>(v->prog.items[0]).value;
    CHECK(text_of(*v, iff.span) == "if x < 0 then { let t = 1; t } else [1, 2, 3].x");
    CHECK(text_of(*v, iff.args[1]->span) == "{ let t = 1; t }");
    CHECK(text_of(*v, iff.args[1]->lets[0].span) == "let t = 1");
    auto w = parse_text("surface = not x < 1;");
    CHECK(text_of(*w, std::get<SurfaceDecl>(w->prog.items[0]).value->span) == "not x < 1");
}

TEST_CASE("line:col counts code points: UTF-8 before a token on the same line counts once", "[unit][parser]") {
    // "/* éé */ " is 9 characters but 11 bytes
    const std::string src = "/* \xC3\xA9\xC3\xA9 */ surface = bad;";
    auto u = parse_text(src);
    REQUIRE_FALSE(u->diags.has_errors());
    const Expr& e = *std::get<SurfaceDecl>(u->prog.items[0]).value;
    CHECK(e.span.begin == 21); // bytes
    LineCol lc = u->sm.line_col(u->file, e.span.begin);
    CHECK(lc.line == 1);
    CHECK(lc.col == 20); // code points

    // a 3-byte and a 4-byte character in a line comment on the line above do not matter; on the
    // same line, in a block comment, each counts once
    auto r = compile_source("u.isf", "// \xE2\x82\xAC\n/*\xE2\x82\xAC\xF0\x9F\x98\x80*/ surface = bad;");
    REQUIRE_FALSE(r->ok);
    std::string m = r->messages();
    CHECK(m.find("u.isf:2:18: error: unknown name 'bad'") == 0);
    // the caret sits under the token in characters, not bytes
    CHECK(m.find("\n" + std::string(17, ' ') + "^~~\n") != std::string::npos);
}

TEST_CASE("line:col with CRLF line ends and tabs", "[unit][parser]") {
    auto r = compile_source("crlf.isf", "let a = 1;\r\n\tsurface = radus;\r\n");
    REQUIRE_FALSE(r->ok);
    // the tab is one column; the '\r' is not part of the line shown
    CHECK(r->messages() == "crlf.isf:2:12: error: unknown name 'radus'\n\tsurface = radus;\n\t          ^~~~~\n");
}

// ------------------------------------------------------------------------------------------------
// Recovery: one mistake, one error

TEST_CASE("parser: recovery goes on with the next item, without cascades", "[unit][parser]") {
    {
        auto u = parse_text("let a = ;\nlet b = 2;\nsurface = x;");
        CHECK(u->diags.error_count() == 1);
        bool have_b = false, have_surface = false;
        for (const Item& it : u->prog.items) {
            if (auto* l = std::get_if<LetDecl>(&it)) have_b |= l->name == "b";
            have_surface |= std::holds_alternative<SurfaceDecl>(it);
        }
        CHECK(have_b);
        CHECK(have_surface);
    }
    // a stray character is reported once, not again by the parser
    for (const char* src : {"surface = x $ 1;", "surface = x ! y;", "surface = !x;", "surface = $;",
                            "camera { fov = 40 $; } surface = x;"}) {
        INFO(src);
        auto r = compile_source("t.isf", src);
        CHECK_FALSE(r->ok);
        CHECK(r->diags.error_count() == 1);
    }
    // a syntax error inside a function body: its uses are not "unknown function" as well
    for (const char* src : {"fn f(a) { let t = ; t } surface = f(x);", "fn f(a) { let t = 1 t } surface = f(x);",
                            "fn f(a) = a +; surface = f(x);", "fn f(a) { a\nsurface = f(x);",
                            "let a = ; surface = x - a;", "param r; surface = x - r;", "param r = ; surface = x - r;"}) {
        INFO(src);
        auto r = compile_source("t.isf", src);
        CHECK_FALSE(r->ok);
        CHECK(r->diags.error_count() == 1);
        INFO(r->messages());
        CHECK(r->messages().find("unknown") == std::string::npos);
    }
    // a missing '}' of a settings block, before the next item
    {
        auto u = parse_text("camera { eye = [0, 0, 1];\nsurface = x;");
        REQUIRE(u->diags.error_count() == 1);
        CHECK(u->diags.all()[0].message == "expected '}' to close 'camera', found 'surface'");
        CHECK(std::holds_alternative<SurfaceDecl>(u->prog.items.back()));
    }
    // an error inside a block: the rest of the block is skipped, not parsed as items
    {
        auto u = parse_text("fn f(a) { let t = (1 + ; { t } }\nsurface = f(x);");
        CHECK(u->diags.error_count() == 1);
        CHECK(std::holds_alternative<SurfaceDecl>(u->prog.items.back()));
    }
    // several independent errors are all reported
    {
        auto u = parse_text("let a = ;\nlet b = 1 +;\nsurface = (x;");
        CHECK(u->diags.error_count() == 3);
    }
}

// ------------------------------------------------------------------------------------------------
// The nesting limit

namespace {

void check_too_deep(const std::string& src,
                    const std::string& message = "expression is nested too deeply (the limit is 10000 levels)") {
    auto r = compile_source("deep.isf", src);
    CHECK_FALSE(r->ok);
    REQUIRE(r->diags.error_count() == 1);
    const Diagnostic& d = r->diags.all()[0];
    CHECK(d.message == message);
    CHECK(d.span.file == 1); // the user's file, not an internal error
}

} // namespace

TEST_CASE("nesting limit: 100000 nested parentheses", "[unit][parser][limits]") {
    check_too_deep("surface = " + repeat("(", 100000) + "x" + repeat(")", 100000) + ";\n");
}

TEST_CASE("nesting limit: 100000 nested calls", "[unit][parser][limits]") {
    check_too_deep("fn f(a) = a;\nsurface = " + repeat("f(", 100000) + "x" + repeat(")", 100000) + ";\n");
}

TEST_CASE("nesting limit: a chain of 200000 terms", "[unit][parser][limits]") {
    const std::string chain = "expression is too long: a chain of more than 10000 operators nests too deeply (the "
                              "limit is 10000 levels); split it with 'let'";
    check_too_deep("surface = 1" + repeat("+1", 199999) + ";\n", chain);
    check_too_deep("surface = x" + repeat("*x", 199999) + ";\n", chain);
}

TEST_CASE("nesting limit: other deep shapes", "[unit][parser][limits]") {
    const size_t n = 100000;
    check_too_deep("surface = " + repeat("-", n) + "x;\n");
    check_too_deep("surface = x" + repeat("^x", n) + ";\n");
    check_too_deep("surface = if " + repeat("not ", n) + "x < 0 then 1 else 2;\n");
    check_too_deep("surface = p" + repeat(".x", n) + ";\n");
    check_too_deep("surface = " + repeat("[", n) + "x" + repeat(", 1, 1]", n) + ".x;\n");
    check_too_deep("surface = " + repeat("{", n) + "x" + repeat("}", n) + ";\n");
    check_too_deep("surface = " + repeat("if x < 0 then 1 else ", n) + "x;\n");
}

TEST_CASE("nesting limit: deep but within the limit compiles", "[unit][parser][limits]") {
    auto a = compile_source("deep.isf", "surface = " + repeat("(", 3000) + "x" + repeat(")", 3000) + " - 1;\n");
    CHECK(a->messages() == "");
    CHECK(a->ok);
    auto b = compile_source("deep.isf", "surface = x" + repeat("+1", 5000) + ";\n");
    CHECK(b->messages() == "");
    CHECK(b->ok);
    // a lower limit applies to the parser alone
    ParseLimits lim;
    lim.max_depth = 50;
    auto u = parse_text("surface = " + repeat("(", 60) + "x" + repeat(")", 60) + ";", lim);
    REQUIRE(u->diags.error_count() == 1);
    CHECK(u->diags.all()[0].message == "expression is nested too deeply (the limit is 50 levels)");
    auto v = parse_text("surface = " + repeat("(", 20) + "x" + repeat(")", 20) + ";", lim);
    CHECK_FALSE(v->diags.has_errors());
}
