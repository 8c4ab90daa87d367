// Hostile input, in the process: every case of tests/hostile_inputs.hpp fails to compile with its
// expected first error, a bounded number of errors, and well-formed diagnostics (no crash, no stack
// overflow: a crash or a hang fails the whole executable).  Also: the compiler's limits are what
// lang/REFERENCE.md section 10.1 says, each can be changed, and input just inside them compiles.
#include <catch2/catch.hpp>

#include "hostile_inputs.hpp"
#include "support.hpp"

#include <string>

using namespace isf;
using namespace isf::test;

namespace {

// The header lines ("NAME:LINE:COL: error: ...") of formatted diagnostics.
std::vector<std::string> error_headers(const std::string& messages, const std::string& name) {
    std::vector<std::string> out;
    size_t pos = 0;
    while (pos < messages.size()) {
        size_t nl = messages.find('\n', pos);
        if (nl == std::string::npos) nl = messages.size();
        std::string line = messages.substr(pos, nl - pos);
        if (line.rfind(name + ":", 0) == 0 && line.find(": error: ") != std::string::npos) out.push_back(line);
        pos = nl + 1;
    }
    return out;
}

// Does header "NAME:L:C: error: MSG" match expect "L:C: error: PREFIX" (C = 0: any column)?
bool matches(const std::string& header, const std::string& name, const std::string& expect) {
    std::string rest = header.substr(name.size() + 1);
    size_t c1 = expect.find(':'), c2 = expect.find(':', c1 + 1);
    std::string line = expect.substr(0, c1), col = expect.substr(c1 + 1, c2 - c1 - 1), tail = expect.substr(c2);
    size_t h1 = rest.find(':'), h2 = rest.find(':', h1 + 1);
    if (h1 == std::string::npos || h2 == std::string::npos) return false;
    if (rest.substr(0, h1) != line) return false;
    if (col != "0" && rest.substr(h1 + 1, h2 - h1 - 1) != col) return false;
    return rest.compare(h2, tail.size(), tail) == 0;
}

} // namespace

TEST_CASE("hostile input: each case fails with its first error and a bounded number of errors", "[error][hostile]") {
    for (const Hostile& c : hostile_inputs()) {
        std::string name = "hostile.isf";
        auto r = compile_source(name, c.source);
        std::string msgs = r->messages();
        INFO("case: " << c.name << "\nfirst 2000 bytes of the diagnostics:\n" << msgs.substr(0, 2000));
        CHECK_FALSE(r->ok);
        std::vector<std::string> headers = error_headers(msgs, name);
        REQUIRE_FALSE(headers.empty());
        CHECK(matches(headers[0], name, c.expect));
        CHECK(headers.size() <= c.max_errors);
        CHECK(msgs.find("internal compiler error") == std::string::npos);
        // a long source line is shown as a window around the error, not whole
        CHECK(msgs.size() < 50 * 1024 + 400 * headers.size());
    }
}

TEST_CASE("hostile input: just inside the limits compiles", "[error][hostile]") {
    // 9990 parentheses, a chain of 9000 operators, 5000 chained functions, 18 levels of a function
    // that calls the one below twice (2^19 calls), a surface of 40000 operations
    std::string parens = "surface = " + repeat("(", 9990) + "length(p) - 1" + repeat(")", 9990) + ";\n";
    std::string chain = "surface = length(p) - 1" + repeat(" + 0.001 * x", 4500) + ";\n";
    std::string fns = "fn f0(x) = x;\n";
    for (int i = 1; i < 5000; i++) fns += "fn f" + std::to_string(i) + "(x) = f" + std::to_string(i - 1) + "(x) + 1;\n";
    fns += "surface = f4999(length(p)) - 5000;\n";
    std::string twice = "fn f0(x) = x;\n";
    for (int i = 1; i <= 18; i++)
        twice += "fn f" + std::to_string(i) + "(x) = f" + std::to_string(i - 1) + "(f" + std::to_string(i - 1) + "(x));\n";
    twice += "surface = f18(length(p)) - 1;\n";
    std::string big = "fn g(p) {\n  let a0 = length(p);\n";
    for (int i = 1; i < 20000; i++) big += "  let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " * 1.0000001 + 0.5;\n";
    big += "  a19999 - 1\n}\nsurface = g(p);\n";
    for (const std::string* s : {&parens, &chain, &fns, &twice, &big}) {
        auto r = compile_source("inside.isf", *s);
        INFO(r->messages().substr(0, 2000));
        CHECK(r->ok);
    }
}

TEST_CASE("hostile input: the limits can be changed", "[error][hostile]") {
    std::string src = "fn f(x) = x * 0.5 + 1;\nsurface = f(f(f(f(length(p))))) - 1;\n";
    FrontendOptions o;
    REQUIRE(compile_source("t.isf", src, o)->ok);
    o.parse.max_depth = 3;
    CHECK(compile_source("t.isf", src, o)->messages().find("nested too deeply (the limit is 3 levels)") != std::string::npos);
    o = {};
    o.lower.max_inlined_calls = 3;
    CHECK(compile_source("t.isf", src, o)->messages().find("t.isf:2:11: error: too many function calls to inline (more than 3)") !=
          std::string::npos);
    o = {};
    o.lower.max_depth = 6;
    CHECK(compile_source("t.isf", src, o)->messages().find("nested too deeply through function calls (the limit is 6 levels") !=
          std::string::npos);
    o = {};
    o.lower.max_nodes = 8;
    CHECK(compile_source("t.isf", src, o)->messages().find("the expression graph is too large (more than 8 operations") !=
          std::string::npos);
    o = {};
    o.max_kernel_nodes = 5;
    CHECK(compile_source("t.isf", src, o)->messages().find("t.isf:2:1: error: the surface needs") != std::string::npos);
    // the time limit: a deadline already passed stops the compile at the first check, with an error
    o = {};
    o.max_seconds = 1e-9;
    std::string big = "fn g(p) {\n  let a0 = length(p);\n";
    for (int i = 1; i < 5000; i++) big += "  let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " * 1.0000001 + 0.5;\n";
    big += "  a4999 - 1\n}\nsurface = g(p);\n";
    auto r = compile_source("t.isf", big, o);
    CHECK_FALSE(r->ok);
    CHECK(r->messages().find("error: compiling took longer than the time limit (1e-09 s)") != std::string::npos);
    o.max_seconds = 0; // no limit
    CHECK(compile_source("t.isf", big, o)->ok);
}
