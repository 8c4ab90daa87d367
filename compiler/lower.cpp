#include "lower.hpp"

#include "point_ops.hpp"

#include "lang/builtins.hpp"

#include "isf/noise.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <unordered_map>

namespace isf {

namespace {

struct Value {
    Type type = Type::Scalar;
    uint32_t id[3] = {0, 0, 0};
    bool error = false; // a poisoned value: an error was reported already, stay quiet downstream
};

struct LowerAbort {};

class Lowerer {
  public:
    Lowerer(const Module& m, Diagnostics& d, Lowered& out, LowerLimits lim)
        : m_(m), diags_(d), g_(out.graph), scene_(out.scene), limits_(lim) {}

    bool run() {
        try {
            vars_[0] = emit({Op::VarX});
            vars_[1] = emit({Op::VarY});
            vars_[2] = emit({Op::VarZ});
            globals_.resize(m_.globals.size());
            g_.params.resize(m_.param_globals.size());
            for (const Program& prog : m_.programs)
                for (const Item& item : prog.items) lower_item(item);
            if (!m_.surface) {
                uint32_t file = uint32_t(m_.programs.size() - 1);
                diags_.error(Span{file, 0, 0}, "no 'surface' declaration: add one, e.g. 'surface = length(p) - 1;'");
                return false;
            }
        } catch (LowerAbort&) {
            return false;
        }
        return !diags_.has_errors();
    }

  private:
    const Module& m_;
    Diagnostics& diags_;
    Graph& g_;
    Scene& scene_;
    LowerLimits limits_;
    uint32_t vars_[3] = {0, 0, 0};
    std::vector<Value> globals_;
    std::vector<Value> frame_;
    struct Call {
        const FnDecl* fn;
        Span site;
    };
    std::vector<Call> calls_;
    std::set<std::tuple<uint32_t, uint32_t, std::string>> reported_;
    std::unordered_map<uint64_t, uint32_t> consts_;
    size_t inlined_ = 0;  // function calls inlined so far
    uint32_t depth_ = 0;  // lower_expr's recursion depth
    uint64_t work_ = 0;   // nodes emitted and calls inlined, for the deadline checks

    // ---- emission ----
    // A limit was passed: one error, at the outermost call being inlined (or at expression e).
    [[noreturn]] void over_limit(const std::string& msg, const Expr* e = nullptr) {
        uint32_t file = uint32_t(m_.programs.size() - 1);
        Span at = !calls_.empty() ? calls_.front().site : e ? e->span : Span{file, 0, 0};
        diags_.error(at, msg);
        throw LowerAbort{};
    }
    void check_deadline() {
        if (std::chrono::steady_clock::now() > limits_.deadline)
            over_limit("compiling took longer than the time limit (" + seconds_text(limits_.seconds) + ")");
    }
    static std::string seconds_text(double s) {
        char buf[64];
        snprintf(buf, sizeof buf, "%g s", s);
        return buf;
    }
    uint32_t emit(Node n) {
        if (g_.nodes.size() >= limits_.max_nodes)
            over_limit("the expression graph is too large (more than " + std::to_string(limits_.max_nodes) +
                       " operations after inlining functions)");
        if ((++work_ & 4095) == 0) check_deadline();
        return g_.add(n);
    }
    uint32_t konst(double v) { return emit({Op::Const, 0, 0, 0, 0, v}); }
    uint32_t op1(Op op, uint32_t a) { return emit({op, 0, a}); }
    uint32_t op2(Op op, uint32_t a, uint32_t b) { return emit({op, 0, a, b}); }
    uint32_t op3(Op op, uint32_t a, uint32_t b, uint32_t c) { return emit({op, 0, a, b, c}); }

    static Value scalar(uint32_t id) {
        Value v;
        v.type = Type::Scalar;
        v.id[0] = id;
        return v;
    }
    static Value boolean(uint32_t id) {
        Value v;
        v.type = Type::Bool;
        v.id[0] = id;
        return v;
    }
    static Value vec(uint32_t x, uint32_t y, uint32_t z) {
        Value v;
        v.type = Type::Vec3;
        v.id[0] = x, v.id[1] = y, v.id[2] = z;
        return v;
    }
    static Value poison() {
        Value v;
        v.error = true;
        return v;
    }
    // component i of v, broadcasting a scalar
    static uint32_t comp(const Value& v, int i) { return v.type == Type::Vec3 ? v.id[i] : v.id[0]; }

    // Per component, with scalar operands broadcast when the other is a vec3.
    template <class F> Value map2(const Value& a, const Value& b, F f) {
        if (a.type == Type::Vec3 || b.type == Type::Vec3)
            return vec(f(comp(a, 0), comp(b, 0)), f(comp(a, 1), comp(b, 1)), f(comp(a, 2), comp(b, 2)));
        return scalar(f(a.id[0], b.id[0]));
    }
    template <class F> Value map1(const Value& a, F f) {
        if (a.type == Type::Vec3) return vec(f(a.id[0]), f(a.id[1]), f(a.id[2]));
        return scalar(f(a.id[0]));
    }
    template <class F> Value map3(const Value& a, const Value& b, const Value& c, F f) {
        if (a.type == Type::Vec3 || b.type == Type::Vec3 || c.type == Type::Vec3)
            return vec(f(comp(a, 0), comp(b, 0), comp(c, 0)), f(comp(a, 1), comp(b, 1), comp(c, 1)),
                       f(comp(a, 2), comp(b, 2), comp(c, 2)));
        return scalar(f(a.id[0], b.id[0], c.id[0]));
    }

    // ---- diagnostics inside (possibly inlined) code ----
    // Returns false when the same error was reported already (the caller then adds no notes).
    bool error(Span span, const std::string& msg) {
        if (!reported_.insert({span.file, span.begin, msg}).second) return false;
        diags_.error(span, msg);
        size_t shown = 0;
        for (size_t i = calls_.size(); i-- > 0 && shown < 3; shown++)
            diags_.note(calls_[i].site, "in this call of '" + calls_[i].fn->name + "'");
        return true;
    }

    // ---- items ----
    void lower_item(const Item& item) {
        if (auto* l = std::get_if<LetDecl>(&item)) {
            frame_.clear();
            Value v = lower_expr(*l->value);
            if (l->global >= 0) globals_[l->global] = v;
        } else if (auto* p = std::get_if<ParamDecl>(&item)) {
            lower_param(*p);
        } else if (std::holds_alternative<FnDecl>(item)) {
            // functions are lowered where they are called
        } else if (auto* s = std::get_if<SurfaceDecl>(&item)) {
            if (s != m_.surface) return;
            frame_.clear();
            Value v = lower_expr(*s->value);
            if (v.error) return;
            if (v.type != Type::Scalar) {
                error(s->value->span, std::string("the surface must be a scalar expression (its zero set is drawn), not a ") +
                                          type_name(v.type) + (v.type == Type::Vec3 ? "; did you mean length(...)?" : ""));
                return;
            }
            g_.outputs = {v.id[0]};
            g_.output_names = {"surface"};
        } else if (auto* b = std::get_if<SettingsBlock>(&item)) {
            lower_settings(*b);
        }
    }

    void lower_param(const ParamDecl& p) {
        int gi = p.global;
        frame_.clear();
        Value v = lower_expr(*p.value);
        if (gi < 0) return;
        const GlobalInfo& info = m_.globals[gi];
        double value = 0;
        if (!v.error) {
            if (v.type != Type::Scalar) {
                error(p.value->span, std::string("a param is a number; this default value is a ") + type_name(v.type));
            } else {
                std::string why;
                if (!const_value(g_, v.id[0], value, why))
                    error(p.value->span, "the default value of param '" + p.name + "' must be a constant (it depends on " +
                                             why + ")");
                else if (!std::isfinite(value))
                    error(p.value->span, "the default value of param '" + p.name + "' is not finite");
            }
        }
        g_.params[info.param_index] = {p.name, value};
        Node n{Op::Param, int32_t(info.param_index)};
        globals_[gi] = scalar(emit(n));
    }

    bool const_setting(const Setting& s, Type want, double out[3]) {
        frame_.clear();
        Value v = lower_expr(*s.value);
        if (v.error) return false;
        if (v.type != want) {
            error(s.value->span, "setting '" + s.key + "' must be a " + type_name(want) + ", not a " + type_name(v.type));
            return false;
        }
        int n = want == Type::Vec3 ? 3 : 1;
        for (int i = 0; i < n; i++) {
            std::string why;
            if (!const_value(g_, v.id[i], out[i], why)) {
                error(s.value->span, "setting '" + s.key + "' must be a constant (it depends on " + why + ")");
                return false;
            }
            if (!std::isfinite(out[i])) {
                error(s.value->span, "setting '" + s.key + "' is not finite");
                return false;
            }
        }
        return true;
    }

    void lower_settings(const SettingsBlock& b) {
        std::vector<SettingSpec> schema = settings_schema(b.kind);
        bool have_box_min = false, have_box_max = false, have_center = false, have_radius = false;
        for (const Setting& s : b.fields) {
            const SettingSpec* spec = nullptr;
            for (const SettingSpec& sp : schema)
                if (s.key == sp.key) spec = &sp;
            if (!spec) continue; // reported by resolve
            double v[3] = {0, 0, 0};
            if (!const_setting(s, spec->type, v)) continue;
            Vec3d v3{v[0], v[1], v[2]};
            Span at = s.value->span;
            auto positive = [&](const char* what) {
                if (v[0] > 0) return true;
                error(at, std::string("'") + s.key + "' must be " + what);
                return false;
            };
            auto nonzero = [&]() {
                if (v[0] != 0 || v[1] != 0 || v[2] != 0) return true;
                error(at, "'" + s.key + "' is a direction: it must not be the zero vector");
                return false;
            };
            auto nonnegative = [&](int n) {
                for (int i = 0; i < n; i++)
                    if (v[i] < 0) {
                        error(at, "'" + s.key + "' must not be negative");
                        return false;
                    }
                return true;
            };
            const std::string& k = s.key;
            switch (b.kind) {
            case SettingsBlock::Kind::Camera:
                if (k == "eye") scene_.eye = v3;
                else if (k == "target") scene_.target = v3;
                else if (k == "up") {
                    if (nonzero()) scene_.up = v3;
                }
                else if (k == "fov") {
                    if (!(v[0] > 0 && v[0] < 180)) error(at, "'fov' is the vertical field of view in degrees: it must lie between 0 and 180");
                    else scene_.fov_deg = v[0];
                }
                break;
            case SettingsBlock::Kind::Light:
                if (k == "direction") {
                    if (nonzero()) scene_.light_dir = v3;
                } else if (k == "color" || k == "colour") {
                    if (nonnegative(3)) scene_.light_color = v3;
                } else if (k == "albedo") {
                    if (nonnegative(3)) scene_.albedo = v3;
                } else if (k == "ambient") {
                    if (nonnegative(1)) scene_.ambient = v[0];
                } else if (k == "specular") {
                    if (nonnegative(1)) scene_.specular = v[0];
                }
                else if (k == "shininess") {
                    if (positive("positive")) scene_.shininess = v[0];
                }
                break;
            case SettingsBlock::Kind::Image:
                if (k == "width" || k == "height") {
                    if (!(v[0] >= 1 && v[0] <= kMaxImageSide && v[0] == std::floor(v[0]))) {
                        error(at, "'" + k + "' must be a whole number of pixels from 1 to " + std::to_string(kMaxImageSide));
                    } else if (k == "width") {
                        scene_.width = int(v[0]);
                    } else {
                        scene_.height = int(v[0]);
                    }
                } else if (k == "background") {
                    if (nonnegative(3)) scene_.background = v3;
                }
                break;
            case SettingsBlock::Kind::BoundsSphere:
                scene_.bounds = Scene::Bounds::Sphere;
                if (k == "center") scene_.bounds_center = v3, have_center = true;
                else if (k == "radius") {
                    have_radius = true; // (an invalid value is reported here, not again below)
                    if (positive("positive")) scene_.bounds_radius = v[0];
                }
                break;
            case SettingsBlock::Kind::BoundsBox:
                scene_.bounds = Scene::Bounds::Box;
                if (k == "min") scene_.bounds_min = v3, have_box_min = true;
                else if (k == "max") scene_.bounds_max = v3, have_box_max = true;
                break;
            }
        }
        if (b.kind == SettingsBlock::Kind::BoundsSphere) {
            scene_.bounds = Scene::Bounds::Sphere;
            if (!have_radius) error(b.span, "'bounds sphere' needs a positive 'radius'");
            (void)have_center;
        }
        if (b.kind == SettingsBlock::Kind::BoundsBox) {
            scene_.bounds = Scene::Bounds::Box;
            if (!have_box_min || !have_box_max) error(b.span, "'bounds box' needs both 'min' and 'max'");
            else
                for (int i = 0; i < 3; i++)
                    if (!(scene_.bounds_min[i] < scene_.bounds_max[i])) {
                        error(b.span, "'bounds box': 'min' must be below 'max' in every coordinate");
                        break;
                    }
        }
        if (b.kind == SettingsBlock::Kind::Camera) {
            Vec3d d{scene_.target[0] - scene_.eye[0], scene_.target[1] - scene_.eye[1], scene_.target[2] - scene_.eye[2]};
            if (d[0] == 0 && d[1] == 0 && d[2] == 0) {
                error(b.span, "the camera's 'eye' and 'target' are the same point");
            } else {
                // up parallel to the view direction: the renderer picks another up; say so
                const Vec3d& u = scene_.up;
                Vec3d c{d[1] * u[2] - d[2] * u[1], d[2] * u[0] - d[0] * u[2], d[0] * u[1] - d[1] * u[0]};
                double cl = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
                double dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
                if (cl <= 1e-9 * dl * ul)
                    diags_.warning(b.span, "the camera's 'up' is parallel to its view direction; another up direction "
                                           "will be used");
            }
        }
    }

    // ---- expressions ----
    Value lower_expr(const Expr& e) {
        if (depth_ >= limits_.max_depth)
            over_limit("expressions are nested too deeply through function calls (the limit is " +
                           std::to_string(limits_.max_depth) + " levels after inlining)",
                       &e);
        depth_++;
        struct Leave {
            uint32_t& d;
            ~Leave() { d--; }
        } leave{depth_};
        return lower_expr_at(e);
    }
    Value lower_expr_at(const Expr& e) {
        switch (e.kind) {
        case Expr::Kind::Number: return scalar(konst(e.number));
        case Expr::Kind::Name: return lower_name(e);
        case Expr::Kind::Vector: {
            Value c[3];
            for (int i = 0; i < 3; i++) {
                c[i] = lower_expr(*e.args[i]);
                if (c[i].error) return poison();
                if (c[i].type != Type::Scalar) {
                    error(e.args[i]->span, std::string("a vector literal's components are numbers; this one is a ") +
                                               type_name(c[i].type));
                    return poison();
                }
            }
            return vec(c[0].id[0], c[1].id[0], c[2].id[0]);
        }
        case Expr::Kind::Unary: {
            Value a = lower_expr(*e.args[0]);
            if (a.error) return a;
            if (e.uop == UnaryOp::Not) {
                if (a.type != Type::Bool) {
                    error(e.span, std::string("'not' needs a condition (a comparison), not a ") + type_name(a.type));
                    return poison();
                }
                return boolean(op1(Op::Not, a.id[0]));
            }
            if (a.type == Type::Bool) {
                error(e.span, "'-' needs a number or a vec3, not a condition (bool)");
                return poison();
            }
            return map1(a, [&](uint32_t x) { return op1(Op::Neg, x); });
        }
        case Expr::Kind::Binary: return lower_binary(e);
        case Expr::Kind::Call: return lower_call(e);
        case Expr::Kind::Member: {
            Value a = lower_expr(*e.args[0]);
            if (a.error) return a;
            if (a.type != Type::Vec3) {
                error(e.span, "'." + e.name + "' takes a component of a vec3, but this is a " + std::string(type_name(a.type)));
                return poison();
            }
            int i = e.name == "x" ? 0 : e.name == "y" ? 1 : e.name == "z" ? 2 : -1;
            if (i < 0) return poison(); // reported by resolve
            return scalar(a.id[i]);
        }
        case Expr::Kind::If: {
            Value c = lower_expr(*e.args[0]);
            Value t = lower_expr(*e.args[1]);
            Value f = lower_expr(*e.args[2]);
            if (c.error || t.error || f.error) return poison();
            if (c.type != Type::Bool) {
                error(e.args[0]->span, std::string("the condition of 'if' must be a comparison, not a ") + type_name(c.type));
                return poison();
            }
            if (t.type == Type::Bool || f.type == Type::Bool) {
                error(e.span, "the branches of 'if' must be numbers or vec3 (a condition cannot be selected)");
                return poison();
            }
            if (t.type != f.type) {
                error(e.span, std::string("the branches of 'if' have different types: ") + type_name(t.type) + " and " +
                                  type_name(f.type));
                return poison();
            }
            return map2(t, f, [&](uint32_t a, uint32_t b) { return op3(Op::Select, c.id[0], a, b); });
        }
        case Expr::Kind::Block: {
            for (const LetDecl& l : e.lets) {
                Value v = lower_expr(*l.value);
                set_local(l.slot, v);
            }
            return lower_expr(*e.args[0]);
        }
        }
        return poison();
    }

    void set_local(uint32_t slot, const Value& v) {
        if (slot >= frame_.size()) frame_.resize(slot + 1, poison());
        frame_[slot] = v;
    }

    Value lower_name(const Expr& e) {
        switch (e.ref.kind) {
        case Ref::Kind::Local: return e.ref.index < frame_.size() ? frame_[e.ref.index] : poison();
        case Ref::Kind::Global: return globals_[e.ref.index].error ? poison() : globals_[e.ref.index];
        case Ref::Kind::Point:
            if (e.ref.index == 0) return vec(vars_[0], vars_[1], vars_[2]);
            return scalar(vars_[e.ref.index - 1]);
        default: return poison(); // unresolved: reported by resolve
        }
    }

    Value lower_binary(const Expr& e) {
        Value l = lower_expr(*e.args[0]);
        Value r = lower_expr(*e.args[1]);
        if (l.error || r.error) return poison();
        Type result;
        std::string err;
        if (!binary_result_type(e.bop, l.type, r.type, result, err)) {
            error(e.span, err);
            return poison();
        }
        auto both = [&](Op op) { return map2(l, r, [&](uint32_t a, uint32_t b) { return op2(op, a, b); }); };
        switch (e.bop) {
        case BinaryOp::Add: return both(Op::Add);
        case BinaryOp::Sub: return both(Op::Sub);
        case BinaryOp::Mul: return both(Op::Mul);
        case BinaryOp::Div: return both(Op::Div);
        case BinaryOp::Pow: return both(Op::Pow);
        case BinaryOp::Lt: return boolean(op2(Op::Lt, l.id[0], r.id[0]));
        case BinaryOp::Le: return boolean(op2(Op::Le, l.id[0], r.id[0]));
        case BinaryOp::Gt: return boolean(op2(Op::Gt, l.id[0], r.id[0]));
        case BinaryOp::Ge: return boolean(op2(Op::Ge, l.id[0], r.id[0]));
        case BinaryOp::Eq: return boolean(op2(Op::Eq, l.id[0], r.id[0]));
        case BinaryOp::Ne: return boolean(op2(Op::Ne, l.id[0], r.id[0]));
        case BinaryOp::And: return boolean(op2(Op::And, l.id[0], r.id[0]));
        case BinaryOp::Or: return boolean(op2(Op::Or, l.id[0], r.id[0]));
        }
        return poison();
    }

    Value lower_call(const Expr& e) {
        std::vector<Value> args;
        bool bad = false;
        for (const ExprPtr& a : e.args) {
            args.push_back(lower_expr(*a));
            bad |= args.back().error;
        }
        if (bad) return poison();
        if (e.ref.kind == Ref::Kind::Function) return call_function(e, *m_.fns[e.ref.index], args);
        if (e.ref.kind == Ref::Kind::Builtin) return call_builtin(e, Builtin(e.ref.index), args);
        return poison(); // reported by resolve
    }

    Value call_function(const Expr& e, const FnDecl& fn, const std::vector<Value>& args) {
        for (size_t i = 0; i < args.size(); i++) {
            const FnParam& prm = fn.params[i];
            if (args[i].type == Type::Bool) {
                error(e.args[i]->span, "argument '" + prm.name + "' of '" + fn.name +
                                           "' is a condition (bool); functions take numbers and vec3");
                return poison();
            }
            if (prm.type && *prm.type != args[i].type) {
                if (error(e.args[i]->span, "argument '" + prm.name + "' of '" + fn.name + "' must be a " +
                                               type_name(*prm.type) + ", not a " + type_name(args[i].type)))
                    diags_.note(prm.span, "the parameter is declared here");
                return poison();
            }
        }
        if (++inlined_ > limits_.max_inlined_calls)
            over_limit("too many function calls to inline (more than " + std::to_string(limits_.max_inlined_calls) +
                       "); a function that calls another several times, at many levels, multiplies the calls", &e);
        if ((++work_ & 4095) == 0) check_deadline();
        std::vector<Value> saved = std::move(frame_);
        frame_.clear();
        for (size_t i = 0; i < args.size(); i++) set_local(fn.params[i].slot, args[i]);
        calls_.push_back({&fn, e.span});
        Value r = lower_expr(*fn.body);
        calls_.pop_back();
        frame_ = std::move(saved);
        if (!r.error && r.type == Type::Bool) {
            error(fn.body->span, "function '" + fn.name + "' returns a condition (bool); functions return numbers or vec3");
            return poison();
        }
        return r;
    }

    Value call_builtin(const Expr& e, Builtin b, const std::vector<Value>& args) {
        std::vector<Type> types;
        for (const Value& v : args) types.push_back(v.type);
        Type result;
        std::string err;
        int bad_arg;
        if (!builtin_result_type(b, types, result, err, bad_arg)) {
            error(bad_arg >= 0 ? e.args[bad_arg]->span : e.span, err);
            return poison();
        }
        auto un = [&](Op op) { return map1(args[0], [&](uint32_t x) { return op1(op, x); }); };
        auto bin = [&](Op op) { return map2(args[0], args[1], [&](uint32_t x, uint32_t y) { return op2(op, x, y); }); };
        switch (b) {
        case Builtin::Abs: return un(Op::Abs);
        case Builtin::Sqrt: return un(Op::Sqrt);
        case Builtin::Exp: return un(Op::Exp);
        case Builtin::Log: return un(Op::Log);
        case Builtin::Sin: return un(Op::Sin);
        case Builtin::Cos: return un(Op::Cos);
        case Builtin::Floor: return un(Op::Floor);
        case Builtin::Fract: return un(Op::Fract);
        case Builtin::Pow: return bin(Op::Pow);
        case Builtin::Min: return bin(Op::Min);
        case Builtin::Max: return bin(Op::Max);
        case Builtin::Mod:
            // y * fract(x / y)
            return map2(args[0], args[1],
                        [&](uint32_t x, uint32_t y) { return op2(Op::Mul, y, op1(Op::Fract, op2(Op::Div, x, y))); });
        case Builtin::Clamp:
            return map3(args[0], args[1], args[2],
                        [&](uint32_t x, uint32_t lo, uint32_t hi) { return op2(Op::Min, op2(Op::Max, x, lo), hi); });
        case Builtin::Mix:
            // a + (b - a) * t
            return map3(args[0], args[1], args[2],
                        [&](uint32_t a, uint32_t bb, uint32_t t) { return op2(Op::Add, a, op2(Op::Mul, op2(Op::Sub, bb, a), t)); });
        case Builtin::Smoothstep:
            // t = clamp((x - e0) / (e1 - e0), 0, 1); t * t * (3 - 2 * t)
            return map3(args[0], args[1], args[2], [&](uint32_t e0, uint32_t e1, uint32_t x) {
                uint32_t t = op2(Op::Div, op2(Op::Sub, x, e0), op2(Op::Sub, e1, e0));
                t = op2(Op::Min, op2(Op::Max, t, konst(0)), konst(1));
                uint32_t poly = op2(Op::Sub, konst(3), op2(Op::Mul, konst(2), t));
                return op2(Op::Mul, op2(Op::Mul, t, t), poly);
            });
        case Builtin::Length: return scalar(length(args[0]));
        case Builtin::Dot: return scalar(dot(args[0], args[1]));
        case Builtin::Cross: {
            const Value &a = args[0], &c = args[1];
            auto det = [&](int i, int j) { return op2(Op::Sub, op2(Op::Mul, a.id[i], c.id[j]), op2(Op::Mul, a.id[j], c.id[i])); };
            return vec(det(1, 2), det(2, 0), det(0, 1));
        }
        case Builtin::Normalize: {
            uint32_t len = length(args[0]);
            return vec(op2(Op::Div, args[0].id[0], len), op2(Op::Div, args[0].id[1], len), op2(Op::Div, args[0].id[2], len));
        }
        case Builtin::Vec3:
            if (args.size() == 1) return vec(args[0].id[0], args[0].id[0], args[0].id[0]);
            return vec(args[0].id[0], args[1].id[0], args[2].id[0]);
        case Builtin::Perlin:
        case Builtin::Sparse:
        case Builtin::WorleyF1:
        case Builtin::WorleyF2:
        case Builtin::WorleyF2F1:
        case Builtin::Fbm:
        case Builtin::Turbulence:
        case Builtin::Ridged: return noise_call(e, b, args);
        }
        return poison();
    }

    Value noise_call(const Expr& e, Builtin b, const std::vector<Value>& args) {
        const char* name = builtin_info(b).name;
        auto constant = [&](size_t i, const char* what, double& v) {
            std::string why;
            if (!const_value(g_, args[i].id[0], v, why)) {
                error(e.args[i]->span, std::string("the ") + what + " of '" + name + "' must be a constant (it depends on " + why + ")");
                return false;
            }
            return true;
        };
        bool fractal = b == Builtin::Fbm || b == Builtin::Turbulence || b == Builtin::Ridged;
        size_t seed_at = fractal ? 4 : 1;
        double seed = 0;
        if (args.size() > seed_at) {
            if (!constant(seed_at, "seed", seed)) return poison();
            if (!(seed == std::floor(seed) && std::fabs(seed) <= 1e9)) {
                error(e.args[seed_at]->span, std::string("the seed of '") + name + "' must be a whole number (at most 1e9 in size)");
                return poison();
            }
        }
        Node n{Op::Perlin, int32_t(seed), args[0].id[0], args[0].id[1], args[0].id[2]};
        switch (b) {
        case Builtin::Sparse: n.op = Op::Sparse; break;
        case Builtin::WorleyF1: n.op = Op::Worley, n.kind = ISF_WORLEY_F1; break;
        case Builtin::WorleyF2: n.op = Op::Worley, n.kind = ISF_WORLEY_F2; break;
        case Builtin::WorleyF2F1: n.op = Op::Worley, n.kind = ISF_WORLEY_F2F1; break;
        case Builtin::Fbm: n.op = Op::Fractal, n.kind = ISF_FRACTAL_FBM; break;
        case Builtin::Turbulence: n.op = Op::Fractal, n.kind = ISF_FRACTAL_TURBULENCE; break;
        case Builtin::Ridged: n.op = Op::Fractal, n.kind = ISF_FRACTAL_RIDGED; break;
        default: break;
        }
        if (fractal) {
            double octaves, lac, gain;
            if (!constant(1, "octave count", octaves) || !constant(2, "lacunarity", lac) || !constant(3, "gain", gain))
                return poison();
            if (!(octaves == std::floor(octaves) && octaves >= 1 && octaves <= 64)) {
                error(e.args[1]->span, std::string("the octave count of '") + name + "' must be a whole number from 1 to 64");
                return poison();
            }
            if (!(lac > 0 && std::isfinite(lac))) {
                error(e.args[2]->span, std::string("the lacunarity of '") + name + "' must be a positive number");
                return poison();
            }
            if (!(std::isfinite(gain) && gain >= 0)) {
                error(e.args[3]->span, std::string("the gain of '") + name + "' must be a non-negative number");
                return poison();
            }
            n.count = uint8_t(octaves);
            n.value = lac;
            n.value2 = gain;
        }
        return scalar(emit(n));
    }

    uint32_t dot(const Value& a, const Value& b) {
        uint32_t s = op2(Op::Mul, a.id[0], b.id[0]);
        s = op2(Op::Add, s, op2(Op::Mul, a.id[1], b.id[1]));
        return op2(Op::Add, s, op2(Op::Mul, a.id[2], b.id[2]));
    }
    uint32_t length(const Value& a) {
        uint32_t s = op1(Op::Square, a.id[0]);
        s = op2(Op::Add, s, op1(Op::Square, a.id[1]));
        s = op2(Op::Add, s, op1(Op::Square, a.id[2]));
        return op1(Op::Sqrt, s);
    }
};

} // namespace

bool lower(const Module& module, Diagnostics& diags, Lowered& out, LowerLimits limits) {
    out = Lowered{};
    return Lowerer(module, diags, out, limits).run();
}

bool const_value(const Graph& g, uint32_t node, double& value, std::string& why) {
    // Evaluate the cone of node (an iterative walk: the cone can be deep).
    std::vector<uint32_t> order;
    std::vector<char> seen(node + 1, 0);
    std::vector<uint32_t> stack{node};
    while (!stack.empty()) {
        uint32_t i = stack.back();
        stack.pop_back();
        if (seen[i]) continue;
        seen[i] = 1;
        order.push_back(i);
        const Node& n = g.nodes[i];
        if (n.op == Op::VarX || n.op == Op::VarY || n.op == Op::VarZ) {
            why = "the point p";
            return false;
        }
        if (n.op == Op::Param) {
            why = "param '" + (size_t(n.iarg) < g.params.size() ? g.params[n.iarg].name : std::string("?")) + "'";
            return false;
        }
        for (int k = 0; k < op_arity(n.op); k++) stack.push_back(arg(n, k));
    }
    std::sort(order.begin(), order.end());
    std::unordered_map<uint32_t, double> val;
    for (uint32_t i : order) {
        const Node& n = g.nodes[i];
        double a = op_arity(n.op) > 0 ? val[n.a] : 0, b = op_arity(n.op) > 1 ? val[n.b] : 0,
               c = op_arity(n.op) > 2 ? val[n.c] : 0;
        val[i] = fold_op(n, a, b, c);
    }
    value = val[node];
    return true;
}

} // namespace isf
