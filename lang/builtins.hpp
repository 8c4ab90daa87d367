// The built-in functions of the language and their typing rules.  (The prelude, written in isf,
// builds primitives, CSG and transforms on top of these.)
#pragma once
#include "ast.hpp"

#include <span>
#include <string>

namespace isf {

#define ISF_BUILTINS(X)                                                                                \
    /* name, min args, max args, signature, summary */                                                 \
    X(Abs, "abs", 1, 1, "abs(x)", "absolute value, per component")                                     \
    X(Sqrt, "sqrt", 1, 1, "sqrt(x)", "square root; sqrt(x) = 0 for x < 0")                             \
    X(Exp, "exp", 1, 1, "exp(x)", "e to the x")                                                        \
    X(Log, "log", 1, 1, "log(x)", "natural logarithm; log(x) = log(2^-1022) for x < 2^-1022")          \
    X(Pow, "pow", 2, 2, "pow(x, y)", "x to the y; the same as x ^ y")                                  \
    X(Sin, "sin", 1, 1, "sin(x)", "sine (radians)")                                                    \
    X(Cos, "cos", 1, 1, "cos(x)", "cosine (radians)")                                                  \
    X(Min, "min", 2, 2, "min(a, b)", "the smaller, per component")                                     \
    X(Max, "max", 2, 2, "max(a, b)", "the larger, per component")                                      \
    X(Clamp, "clamp", 3, 3, "clamp(x, lo, hi)", "min(max(x, lo), hi)")                                 \
    X(Mix, "mix", 3, 3, "mix(a, b, t)", "a + (b - a) * t")                                             \
    X(Smoothstep, "smoothstep", 3, 3, "smoothstep(e0, e1, x)", "Hermite step from e0 to e1")           \
    X(Floor, "floor", 1, 1, "floor(x)", "largest integer <= x")                                        \
    X(Fract, "fract", 1, 1, "fract(x)", "x - floor(x)")                                                \
    X(Mod, "mod", 2, 2, "mod(x, y)", "y * fract(x / y): the sign of y")                                \
    X(Length, "length", 1, 1, "length(v)", "Euclidean length of a vec3")                               \
    X(Dot, "dot", 2, 2, "dot(a, b)", "dot product of two vec3")                                        \
    X(Cross, "cross", 2, 2, "cross(a, b)", "cross product of two vec3")                                \
    X(Normalize, "normalize", 1, 1, "normalize(v)", "v / length(v)")                                   \
    X(Vec3, "vec3", 1, 3, "vec3(s) or vec3(x, y, z)", "build a vec3")                                  \
    X(Perlin, "perlin", 1, 2, "perlin(p, seed)", "Perlin's improved gradient noise, |n| <= 1.07")       \
    X(Sparse, "sparse", 1, 2, "sparse(p, seed)", "sparse convolution noise (Lewis)")                   \
    X(WorleyF1, "worley_f1", 1, 2, "worley_f1(p, seed)", "cellular noise: distance to the nearest point") \
    X(WorleyF2, "worley_f2", 1, 2, "worley_f2(p, seed)", "cellular noise: to the second nearest")      \
    X(WorleyF2F1, "worley_f2f1", 1, 2, "worley_f2f1(p, seed)", "cellular noise: F2 - F1")              \
    X(Fbm, "fbm", 4, 5, "fbm(p, octaves, lacunarity, gain, seed)", "fractal sum of perlin")            \
    X(Turbulence, "turbulence", 4, 5, "turbulence(p, octaves, lacunarity, gain, seed)", "sum of |perlin|") \
    X(Ridged, "ridged", 4, 5, "ridged(p, octaves, lacunarity, gain, seed)", "sum of (1 - |perlin|)^2")

enum class Builtin : uint8_t {
#define X(id, name, lo, hi, sig, doc) id,
    ISF_BUILTINS(X)
#undef X
};

struct BuiltinInfo {
    Builtin id;
    const char* name;
    int min_args, max_args;
    const char* signature;
    const char* summary;
};

const BuiltinInfo& builtin_info(Builtin b);
// The builtin called name, or nullptr.
const BuiltinInfo* find_builtin(std::string_view name);
std::span<const BuiltinInfo> all_builtins();

// The result type of b applied to args, or an error message (in err) for a type error.
// Broadcasting: where a builtin works per component, scalar arguments are broadcast to vec3.
bool builtin_result_type(Builtin b, std::span<const Type> args, Type& result, std::string& err, int& bad_arg);

// The result type of a binary operator, or an error message.
bool binary_result_type(BinaryOp op, Type l, Type r, Type& result, std::string& err);

} // namespace isf
