#include "builtins.hpp"

namespace isf {

static const BuiltinInfo kBuiltins[] = {
#define X(id, name, lo, hi, sig, doc) {Builtin::id, name, lo, hi, sig, doc},
    ISF_BUILTINS(X)
#undef X
};

const BuiltinInfo& builtin_info(Builtin b) { return kBuiltins[int(b)]; }

const BuiltinInfo* find_builtin(std::string_view name) {
    for (const BuiltinInfo& b : kBuiltins)
        if (name == b.name) return &b;
    return nullptr;
}

std::span<const BuiltinInfo> all_builtins() { return kBuiltins; }

static std::string ordinal(int i) {
    static const char* names[] = {"first", "second", "third"};
    return i < 3 ? names[i] : std::to_string(i + 1) + "th";
}

bool builtin_result_type(Builtin b, std::span<const Type> args, Type& result, std::string& err, int& bad_arg) {
    const BuiltinInfo& info = builtin_info(b);
    bad_arg = -1;
    for (size_t i = 0; i < args.size(); i++) {
        if (args[i] == Type::Bool) {
            bad_arg = int(i);
            err = std::string("the ") + ordinal(int(i)) + " argument of '" + info.name +
                  "' is a condition (bool); it needs a number or a vec3";
            return false;
        }
    }
    auto need_vec = [&](size_t i) {
        if (args[i] != Type::Vec3) {
            bad_arg = int(i);
            err = std::string("the ") + ordinal(int(i)) + " argument of '" + info.name + "' must be a vec3, not a " +
                  type_name(args[i]);
            return false;
        }
        return true;
    };
    switch (b) {
    case Builtin::Length:
        if (!need_vec(0)) return false;
        result = Type::Scalar;
        return true;
    case Builtin::Dot:
        if (!need_vec(0) || !need_vec(1)) return false;
        result = Type::Scalar;
        return true;
    case Builtin::Cross:
        if (!need_vec(0) || !need_vec(1)) return false;
        result = Type::Vec3;
        return true;
    case Builtin::Normalize:
        if (!need_vec(0)) return false;
        result = Type::Vec3;
        return true;
    case Builtin::Perlin:
    case Builtin::Sparse:
    case Builtin::WorleyF1:
    case Builtin::WorleyF2:
    case Builtin::WorleyF2F1:
    case Builtin::Fbm:
    case Builtin::Turbulence:
    case Builtin::Ridged:
        if (!need_vec(0)) return false;
        for (size_t i = 1; i < args.size(); i++) {
            if (args[i] != Type::Scalar) {
                bad_arg = int(i);
                err = std::string("the ") + ordinal(int(i)) + " argument of '" + info.name + "' must be a number, not a " +
                      type_name(args[i]);
                return false;
            }
        }
        result = Type::Scalar;
        return true;
    case Builtin::Vec3:
        if (args.size() == 2) {
            err = "'vec3' takes one argument (broadcast) or three (x, y, z), not two";
            return false;
        }
        for (size_t i = 0; i < args.size(); i++) {
            if (args[i] != Type::Scalar) {
                bad_arg = int(i);
                err = std::string("the arguments of 'vec3' must be numbers, the ") + ordinal(int(i)) + " is a " +
                      type_name(args[i]);
                return false;
            }
        }
        result = Type::Vec3;
        return true;
    default:
        // per component, with scalars broadcast to vec3
        result = Type::Scalar;
        for (Type t : args)
            if (t == Type::Vec3) result = Type::Vec3;
        return true;
    }
}

bool binary_result_type(BinaryOp op, Type l, Type r, Type& result, std::string& err) {
    switch (op) {
    case BinaryOp::And:
    case BinaryOp::Or:
        if (l != Type::Bool || r != Type::Bool) {
            err = std::string("'") + binary_op_text(op) + "' needs conditions (comparisons) on both sides, not " +
                  type_name(l) + " and " + type_name(r);
            return false;
        }
        result = Type::Bool;
        return true;
    case BinaryOp::Lt:
    case BinaryOp::Le:
    case BinaryOp::Gt:
    case BinaryOp::Ge:
    case BinaryOp::Eq:
    case BinaryOp::Ne:
        if (l != Type::Scalar || r != Type::Scalar) {
            err = std::string("'") + binary_op_text(op) + "' compares numbers, not " + type_name(l) + " and " +
                  type_name(r) + (l == Type::Vec3 || r == Type::Vec3 ? " (compare components, e.g. p.x < 0)" : "");
            return false;
        }
        result = Type::Bool;
        return true;
    default:
        if (l == Type::Bool || r == Type::Bool) {
            err = std::string("'") + binary_op_text(op) + "' needs numbers or vec3, not a condition (bool)";
            return false;
        }
        result = (l == Type::Vec3 || r == Type::Vec3) ? Type::Vec3 : Type::Scalar;
        return true;
    }
}

} // namespace isf
