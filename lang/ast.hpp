// The abstract syntax tree of an .isf file.  Every node carries the span of its source text.
#pragma once
#include "source.hpp"

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace isf {

enum class Type { Scalar, Vec3, Bool };
const char* type_name(Type t);

enum class UnaryOp { Neg, Not };
enum class BinaryOp { Add, Sub, Mul, Div, Pow, Lt, Le, Gt, Ge, Eq, Ne, And, Or };
const char* binary_op_text(BinaryOp op);

// What a Name or Call refers to, filled in by name resolution (resolve.hpp).
struct Ref {
    enum class Kind : uint8_t {
        None,
        Local,    // index: slot in the enclosing frame (function parameters and block lets)
        Global,   // index: Module::globals (top-level let or param)
        Point,    // index: 0 = p, 1 = x, 2 = y, 3 = z
        Builtin,  // index: Builtin
        Function, // index: Module::fns
    };
    Kind kind = Kind::None;
    uint32_t index = 0;
};

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

struct LetDecl {
    std::string name;
    Span name_span;
    ExprPtr value;
    Span span;
    uint32_t slot = 0;   // local slot (block lets), filled in by name resolution
    int32_t global = -1; // Module::globals index (top-level lets), filled in by name resolution
};

struct Expr {
    enum class Kind {
        Number, // number
        Name,   // name
        Vector, // [args0, args1, args2]
        Unary,  // uop args0
        Binary, // args0 bop args1
        Call,   // name(args...)
        Member, // args0 . name   (name is "x", "y" or "z")
        If,     // if args0 then args1 else args2
        Block,  // { lets; args0 }
    };
    Kind kind;
    Span span;
    double number = 0;
    std::string name;
    Span name_span; // Call: the callee; Member: the field
    UnaryOp uop = UnaryOp::Neg;
    BinaryOp bop = BinaryOp::Add;
    std::vector<ExprPtr> args;
    std::vector<LetDecl> lets; // Block
    uint32_t depth = 1;        // height of the tree below (bounded by the parser)
    Ref ref;                   // Name, Call: filled in by name resolution

    Expr(Kind k, Span s) : kind(k), span(s) {}
};

struct ParamDecl {
    std::string name;
    Span name_span;
    ExprPtr value; // the default value, a constant expression
    Span span;
    int32_t global = -1; // Module::globals index, filled in by name resolution
};

struct FnParam {
    std::string name;
    Span span;
    std::optional<Type> type; // an optional annotation `q: vec3`
    uint32_t slot = 0;        // local slot, filled in by name resolution
};

struct FnDecl {
    std::string name;
    Span name_span;
    std::vector<FnParam> params;
    ExprPtr body;
    Span span;
};

struct SurfaceDecl {
    ExprPtr value;
    Span span;
};

struct Setting {
    std::string key;
    Span key_span;
    ExprPtr value;
};

struct SettingsBlock {
    enum class Kind { Camera, Light, Image, BoundsSphere, BoundsBox };
    Kind kind;
    Span span; // the keyword(s)
    std::vector<Setting> fields;
};
const char* settings_name(SettingsBlock::Kind k);

using Item = std::variant<LetDecl, ParamDecl, FnDecl, SurfaceDecl, SettingsBlock>;

struct Program {
    std::vector<Item> items; // in source order
};

} // namespace isf
