// Name resolution: binds every Name and Call in the programs of a Module to what it refers to
// (Expr::ref), checks call arities, settings keys, redefinitions, and rejects recursion.  Types are
// checked during lowering, where functions are instantiated (compiler/lower.hpp).
//
// Scoping: top-level lets and params are visible after their declaration; functions are visible
// everywhere in their file and in later files; a function body sees its parameters, its own block
// lets, the point (p, x, y, z), and the globals declared before the function.  The user's file may
// shadow prelude functions and lets; within one file a name is defined once.
#pragma once
#include "ast.hpp"
#include "diagnostics.hpp"

#include <string>
#include <vector>

namespace isf {

struct GlobalInfo {
    enum class Kind { Let, Param } kind;
    std::string name;
    Span span;
    const LetDecl* let = nullptr;     // Kind::Let
    const ParamDecl* param = nullptr; // Kind::Param
    uint32_t param_index = 0;         // Kind::Param: index in the kernels' params array
    uint32_t file = 0;
};

struct SettingSpec {
    const char* key;
    Type type;
    const char* doc;
};
// The keys a settings block accepts.
std::vector<SettingSpec> settings_schema(SettingsBlock::Kind kind);

struct Module {
    std::vector<Program> programs;          // in order: the prelude, then the user's file
    std::vector<GlobalInfo> globals;        // every top-level let and param, in order
    std::vector<const FnDecl*> fns;         // every function
    std::vector<uint32_t> param_globals;    // globals index of each param, by param index
    const SurfaceDecl* surface = nullptr;   // the user's surface
    std::vector<const SettingsBlock*> settings;
};

// Resolves the programs already in module.programs (index 0 may be the prelude).
void resolve(Module& module, Diagnostics& diags);

// The point names p, x, y, z.
extern const char* const kPointNames[4];

} // namespace isf
