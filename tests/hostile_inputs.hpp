// Hostile and malformed .isf sources, generated (too big to keep as files): deep nesting of every
// construct that nests, very long expressions, exponential inlining, huge literals, random bytes,
// floods of errors, a surface too big to compile.  Each case says where its first error is and how
// it begins; tests/error/hostile_input_test.cpp compiles them in the process, and
// tests/cli/hostile_cli_test.cpp runs isfc on them under a time and memory limit.
// (The small malformed cases, one construct each, are files: tests/error/*.isf.)
#pragma once
#include "support.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace isf::test {

struct Hostile {
    std::string name;
    std::string source;
    std::string expect; // "LINE:COL: error: MESSAGE-PREFIX" of the first error (COL 0: any column)
    size_t max_errors;  // how many errors may be reported at most
};

inline std::vector<Hostile> hostile_inputs() {
    const size_t N = 100000; // the 10^5: ten times the nesting limit
    std::vector<Hostile> h;
    const std::string deep = "expression is nested too deeply (the limit is 10000 levels)";
    // "surface = " is 10 characters: the first construct starts at column 11, and the one that
    // passes the limit (level 10001) at 11 + 10000 * its width.
    h.push_back({"parentheses", "surface = " + repeat("(", N) + "length(p) - 1" + repeat(")", N) + ";\n",
                 "1:10011: error: " + deep, 1});
    h.push_back({"builtin calls", "surface = " + repeat("abs(", N) + "length(p) - 1" + repeat(")", N) + ";\n",
                 "1:40014: error: " + deep, 1});
    h.push_back({"function calls",
                 "fn f(x) = x * 0.5;\nsurface = " + repeat("f(", N) + "length(p)" + repeat(")", N) + " - 1;\n",
                 "2:20012: error: " + deep, 1});
    h.push_back({"unary minus", "surface = " + repeat("-", N) + "(length(p) - 1);\n", "1:10011: error: " + deep, 1});
    h.push_back({"not", "surface = if " + repeat("not ", N) + "x > 0 then 1 else length(p) - 1;\n",
                 "1:0: error: " + deep, 1});
    h.push_back({"blocks", "surface = " + repeat("{ ", N) + "length(p) - 1" + repeat(" }", N) + ";\n",
                 "1:20011: error: " + deep, 1});
    h.push_back({"if", "surface = " + repeat("if x > 0 then 1 else ", N) + "length(p) - 1;\n", "1:0: error: " + deep, 1});
    h.push_back({"vector literals", "surface = length(" + repeat("[", N) + "x" + repeat(", 0, 0]", N) + ") - 1;\n",
                 "1:10017: error: " + deep, 1});
    h.push_back({"powers", "surface = length(p) - 1 + x" + repeat("^x", N) + ";\n", "1:0: error: " + deep, 1});
    // a flat chain of a million operators: an error that says what to do, not a stack overflow
    h.push_back({"a chain of 10^6 operators", "surface = length(p) - 1" + repeat(" + 0.001 * x", 1000000) + ";\n",
                 "1:11: error: expression is too long: a chain of more than 10000 operators", 1});
    // a flood of errors: 10^5 unknown names; 50 are shown
    h.push_back({"10^5 errors", repeat("let a = nope + 1;\n", N) + "surface = length(p) - 1;\n",
                 "1:9: error: unknown name 'nope'", 50});
    // numbers: a literal of 10^5 digits, and one with an exponent of 10^5 digits
    h.push_back({"a literal of 10^5 digits", "surface = length(p) - " + repeat("9", N) + ";\n",
                 "1:23: error: number is too large for a double", 1});
    h.push_back({"an exponent of 10^5 digits", "surface = length(p) - 1e" + repeat("9", N) + ";\n",
                 "1:23: error: number is too large for a double", 1});
    // exponential inlining: each level calls the one below twice
    {
        std::string s = "fn f0(x) = x * 1.01;\n";
        for (int i = 1; i < 40; i++)
            s += "fn f" + std::to_string(i) + "(x) = f" + std::to_string(i - 1) + "(x) + f" + std::to_string(i - 1) +
                 "(x * 0.5);\n";
        h.push_back({"exponential graph", s + "surface = f39(length(p)) - 1;\n",
                     "41:11: error: the expression graph is too large (more than 2000000 operations", 1});
    }
    // ... and the same with the identity at the bottom: exponential work, a graph that stays small
    {
        std::string s = "fn f0(x) = x;\n";
        for (int i = 1; i < 200; i++)
            s += "fn f" + std::to_string(i) + "(x) = f" + std::to_string(i - 1) + "(f" + std::to_string(i - 1) + "(x));\n";
        h.push_back({"exponential calls", s + "surface = f199(length(p)) - 1;\n",
                     "201:11: error: too many function calls to inline (more than 1000000)", 1});
    }
    // a chain of 10^5 functions, each calling the one before: nested through calls, not in the text
    {
        std::string s = "fn f0(x) = x;\n";
        for (size_t i = 1; i < N; i++) s += "fn f" + std::to_string(i) + "(x) = f" + std::to_string(i - 1) + "(x) + 1;\n";
        h.push_back({"10^5 chained functions", s + "surface = f" + std::to_string(N - 1) + "(length(p)) - 1;\n",
                     std::to_string(N + 1) + ":11: error: expressions are nested too deeply through function calls", 1});
    }
    // a surface of 60000 distinct operations after optimisation (over the kernel limit of 50000)
    {
        std::string s = "fn g(p) {\n  let a0 = length(p);\n";
        for (int i = 1; i < 30000; i++)
            s += "  let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " * 1.0000001 + 0.5;\n";
        h.push_back({"a kernel too big to compile", s + "  a29999 - 1\n}\nsurface = g(p);\n",
                     "30004:1: error: the surface needs 60011 operations after optimisation, more than the limit of 50000", 1});
    }
    // random bytes (a fixed seed): every byte value, NULs, broken UTF-8
    {
        std::string s;
        uint64_t x = 0x9e3779b97f4a7c15ull;
        for (int i = 0; i < 1 << 20; i++) {
            x ^= x << 13, x ^= x >> 7, x ^= x << 17;
            s += char(x >> 56);
        }
        h.push_back({"1 MiB of random bytes", s, "1:0: error: ", 50});
    }
    // a very long line: a comment of 10^6 characters, then an error on the same line
    h.push_back({"a line of 10^6 characters", "surface = length(p) - 1; /*" + repeat("x", 1000000) + "*/ oops\n",
                 "1:1000031: error: expected a declaration", 1});
    return h;
}

} // namespace isf::test
