// The REPL's session model (compiler/driver/session.hpp): when an input is complete, how a text splits
// into items, how a definition replaces another and the order that keeps every value declared before
// its uses, and numbers written so that they read back exactly.
#include <catch2/catch.hpp>

#include "session.hpp"
#include "support.hpp"

#include <cmath>
#include <cstring>
#include <random>

using namespace isf::repl;

TEST_CASE("session: an input is complete at the semicolon or brace that closes it", "[unit][session]") {
    CHECK(input_complete("let r = 1;"));
    CHECK(input_complete("let r = 1;\n  "));
    CHECK(!input_complete("let r = 1"));
    CHECK(!input_complete("surface = sphere(p,\n"));
    CHECK(!input_complete("surface = min(f(x), g(y)\n;")); // the ';' is inside the open call
    CHECK(input_complete("surface = min(f(x), g(y));"));
    CHECK(!input_complete("fn f(a) {\n let b = a;"));
    CHECK(input_complete("fn f(a) {\n let b = a;\n b * 2\n}"));
    CHECK(!input_complete("camera { eye = [0, 0, -4];"));
    CHECK(input_complete("camera { eye = [0, 0, -4]; }"));
    CHECK(!input_complete("let r = 1; /* a comment not closed"));
    CHECK(input_complete("let r = 1; /* closed */"));
    CHECK(input_complete("let r = 1; // a line comment"));
    CHECK(input_complete("// only a comment"));
    CHECK(input_complete(""));
    CHECK(input_complete("surface = x);")); // too many closing brackets: complete (its error shows)
}

TEST_CASE("session: a text splits into its items, each with its comments", "[unit][session]") {
    std::string text = "// the radius\nlet r = 1;  let s = [1, 2, 3];\n\n"
                       "fn f(q) { let d = length(q); d - r }\n"
                       "fn g(a) = a * 2;\n"
                       "/* the camera */ camera { eye = [0, 0, -4]; fov = 30; }\n"
                       "bounds sphere { radius = 2; }\n"
                       "param k = 0.5;\n"
                       "surface = f(p) - k;";
    auto pieces = split_items(text);
    REQUIRE(pieces.size() == 8);
    std::vector<std::string> keys;
    for (auto& p : pieces) keys.push_back(p.entry.key);
    CHECK(keys == std::vector<std::string>{"value:r", "value:s", "fn:f", "fn:g", "camera", "bounds", "value:k", "surface"});
    CHECK(pieces[0].entry.text == "// the radius\nlet r = 1;");
    CHECK(pieces[1].entry.text == "let s = [1, 2, 3];");
    CHECK(pieces[2].entry.text == "fn f(q) { let d = length(q); d - r }");
    CHECK(pieces[4].entry.text == "/* the camera */ camera { eye = [0, 0, -4]; fov = 30; }");
    CHECK(pieces[7].entry.text == "surface = f(p) - k;");
    for (auto& p : pieces) CHECK(text.substr(p.begin, p.end - p.begin) == p.entry.text);
    CHECK(pieces[0].entry.defines == "r");
    CHECK(pieces[2].entry.defines == "");
    // uses: identifiers, without components (.x) and without repeats
    Entry e = make_entry("surface = length(p - c) + c.x + f(c);");
    CHECK(e.uses == std::vector<std::string>{"length", "p", "c", "f"});
}

namespace {
std::vector<std::string> keys_of(const std::vector<Entry>& es) {
    std::vector<std::string> k;
    for (auto& e : es) k.push_back(e.key);
    return k;
}
std::vector<Entry> entries(std::initializer_list<const char*> texts) {
    std::vector<Entry> v;
    for (const char* t : texts) v.push_back(make_entry(t));
    return v;
}
} // namespace

TEST_CASE("session: a definition replaces its namesake, in an order that declares values before uses", "[unit][session]") {
    auto cur = entries({"let r = 1;", "surface = sphere(p, r);"});
    // replaced in place
    auto m = merged(cur, entries({"let r = 2;"}));
    CHECK(keys_of(m) == std::vector<std::string>{"value:r", "surface"});
    CHECK(m[0].text == "let r = 2;");
    // a surface that uses a value typed after it moves after that value
    m = merged(entries({"surface = sphere(p, 1);", "let r = 1;"}), entries({"surface = sphere(p, r);"}));
    CHECK(keys_of(m) == std::vector<std::string>{"value:r", "surface"});
    // a let redefined in terms of a later one moves after it, and what uses it follows
    m = merged(entries({"let r = 1;", "surface = sphere(p, r);", "let s = 2;"}), entries({"let r = s * 2;"}));
    CHECK(keys_of(m) == std::vector<std::string>{"value:s", "value:r", "surface"});
    // a param replaces a let of the same name (one namespace), functions and values are apart
    m = merged(entries({"let k = 1;", "fn k(a) = a;"}), entries({"param k = 3;"}));
    CHECK(keys_of(m) == std::vector<std::string>{"value:k", "fn:k"});
    CHECK(m[0].text == "param k = 3;");
    // settings blocks are replaced whole
    m = merged(entries({"camera { fov = 30; }", "surface = x;"}), entries({"camera { fov = 50; }", "bounds box { min = [0,0,0]; max = [1,1,1]; }"}));
    CHECK(keys_of(m) == std::vector<std::string>{"camera", "surface", "bounds"});
    CHECK(m[0].text == "camera { fov = 50; }");
    // a cycle (an error the compiler reports) keeps the given order
    m = ordered(entries({"let a = b;", "let b = a;"}));
    CHECK(keys_of(m) == std::vector<std::string>{"value:a", "value:b"});
    // the session text: one entry after another
    std::vector<size_t> begins;
    std::string t = session_text(entries({"let r = 1;", "surface = r;"}), &begins);
    CHECK(t == "let r = 1;\nsurface = r;\n");
    CHECK(begins == std::vector<size_t>{0, 11});
}

TEST_CASE("session: numbers are written to read back exactly", "[unit][session]") {
    CHECK(number_text(40) == "40");
    CHECK(number_text(-4) == "-4");
    CHECK(number_text(0.1) == "0.1");
    CHECK(number_text(-0.0) == "0");
    CHECK(number_text(1.5e-7) == "1.5e-07");
    CHECK(number_text(1e300) == "1e+300");
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> mant(-1, 1);
    std::uniform_int_distribution<int> ex(-1074, 1024);
    for (int i = 0; i < 20000; i++) {
        double v = std::ldexp(mant(rng), ex(rng));
        if (!std::isfinite(v)) continue;
        std::string s = number_text(v);
        INFO(s);
        CHECK(std::strtod(s.c_str(), nullptr) == (v == 0 ? 0.0 : v));
        // and it is isf: a number, maybe after a unary minus (what the lexer reads)
        if (i % 100 == 0) CHECK(isf::test::compile_ok("surface = x - " + (s[0] == '-' ? "(" + s + ")" : s) + ";") != nullptr);
    }
    CHECK(std::strtod(number_text(4.9406564584124654e-324).c_str(), nullptr) == 4.9406564584124654e-324);
    CHECK(std::strtod(number_text(1.7976931348623157e308).c_str(), nullptr) == 1.7976931348623157e308);
}
