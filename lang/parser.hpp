// The parser: tokens to a Program.  Recursive descent; each function's grammar production is written
// above it.  Errors are collected (with recovery at ';' and '}'), never thrown.
#pragma once
#include "ast.hpp"
#include "diagnostics.hpp"
#include "lexer.hpp"

namespace isf {

struct ParseLimits {
    // Deepest expression tree accepted (parentheses, calls, operator chains); deeper input gets an
    // error instead of exhausting the stack.
    uint32_t max_depth = 10000;
};

Program parse(const SourceManager& sm, uint32_t file, Diagnostics& diags, ParseLimits limits = {});

} // namespace isf
