#include "resolve.hpp"

#include "builtins.hpp"

#include <functional>
#include <map>
#include <set>
#include <unordered_map>

namespace isf {

const char* const kPointNames[4] = {"p", "x", "y", "z"};

std::vector<SettingSpec> settings_schema(SettingsBlock::Kind kind) {
    switch (kind) {
    case SettingsBlock::Kind::Camera:
        return {{"eye", Type::Vec3, "position of the eye"},
                {"target", Type::Vec3, "the point looked at"},
                {"up", Type::Vec3, "the up direction"},
                {"fov", Type::Scalar, "vertical field of view, degrees"}};
    case SettingsBlock::Kind::Light:
        return {{"direction", Type::Vec3, "direction towards the light"},
                {"color", Type::Vec3, "light colour"},
                {"colour", Type::Vec3, "the same as color"},
                {"ambient", Type::Scalar, "ambient term"},
                {"specular", Type::Scalar, "specular strength (0 = none)"},
                {"shininess", Type::Scalar, "specular exponent"},
                {"albedo", Type::Vec3, "surface colour"}};
    case SettingsBlock::Kind::Image:
        return {{"width", Type::Scalar, "pixels"}, {"height", Type::Scalar, "pixels"}, {"background", Type::Vec3, "colour"}};
    case SettingsBlock::Kind::BoundsSphere:
        return {{"center", Type::Vec3, "centre"}, {"radius", Type::Scalar, "radius"}};
    case SettingsBlock::Kind::BoundsBox:
        return {{"min", Type::Vec3, "lowest corner"}, {"max", Type::Vec3, "highest corner"}};
    }
    return {};
}

namespace {

struct Local {
    std::string name;
    uint32_t slot;
};

class Resolver {
  public:
    Resolver(Module& m, Diagnostics& d) : m_(m), diags_(d) {}

    void run() {
        for (uint32_t f = 0; f < m_.programs.size(); f++) {
            hoist_functions(f);
            for (Item& item : m_.programs[f].items) resolve_item(f, item);
        }
        check_recursion();
    }

  private:
    Module& m_;
    Diagnostics& diags_;

    // functions visible from each file: name -> fn index (later files shadow earlier ones)
    std::unordered_map<std::string, uint32_t> fn_by_name_;
    std::vector<uint32_t> fn_file_;
    // globals visible now: name -> globals index
    std::unordered_map<std::string, uint32_t> global_by_name_;
    // all globals by name, including later ones in the current file, for "declared later" notes
    std::unordered_map<std::string, Span> later_globals_;
    // the frame being resolved
    std::vector<Local> locals_;
    uint32_t next_slot_ = 0;
    // calls between user functions, for the recursion check: caller -> (callee, call span)
    std::vector<std::vector<std::pair<uint32_t, Span>>> calls_;
    int current_fn_ = -1;
    uint32_t surface_file_ = 0;

    void hoist_functions(uint32_t file) {
        std::unordered_map<std::string, Span> seen;
        later_globals_.clear();
        for (Item& item : m_.programs[file].items) {
            if (auto* f = std::get_if<FnDecl>(&item)) {
                if (find_builtin(f->name)) {
                    diags_.error(f->name_span, "'" + f->name + "' is a built-in function and cannot be redefined");
                    continue;
                }
                auto [it, fresh] = seen.emplace(f->name, f->name_span);
                if (!fresh) {
                    diags_.error(f->name_span, "redefinition of function '" + f->name + "'");
                    diags_.note(it->second, "first defined here");
                    continue;
                }
                uint32_t idx = uint32_t(m_.fns.size());
                m_.fns.push_back(f);
                fn_file_.push_back(file);
                calls_.emplace_back();
                fn_by_name_[f->name] = idx;
            } else if (auto* l = std::get_if<LetDecl>(&item)) {
                later_globals_.emplace(l->name, l->name_span);
            } else if (auto* p = std::get_if<ParamDecl>(&item)) {
                later_globals_.emplace(p->name, p->name_span);
            }
        }
    }

    bool is_point_name(const std::string& n) const { return n == "p" || n == "x" || n == "y" || n == "z"; }

    // Returns the new global's index, or -1 when the definition is rejected.
    int32_t define_global(uint32_t file, GlobalInfo g, Span name_span) {
        if (is_point_name(g.name)) {
            diags_.error(name_span, "'" + g.name + "' is the point being evaluated and cannot be redefined");
            return -1;
        }
        auto it = global_by_name_.find(g.name);
        if (it != global_by_name_.end() && m_.globals[it->second].file == file) {
            diags_.error(name_span, "redefinition of '" + g.name + "'");
            diags_.note(m_.globals[it->second].span, "first defined here");
            return -1;
        }
        g.file = file;
        int32_t idx = int32_t(m_.globals.size());
        global_by_name_[g.name] = uint32_t(idx);
        m_.globals.push_back(std::move(g));
        return idx;
    }

    void begin_frame() {
        locals_.clear();
        next_slot_ = 0;
    }

    void resolve_item(uint32_t file, Item& item) {
        if (auto* l = std::get_if<LetDecl>(&item)) {
            begin_frame();
            resolve_expr(*l->value);
            l->global = define_global(file, {GlobalInfo::Kind::Let, l->name, l->name_span, l, nullptr, 0, file}, l->name_span);
        } else if (auto* p = std::get_if<ParamDecl>(&item)) {
            begin_frame();
            resolve_expr(*p->value);
            p->global = define_global(
                file, {GlobalInfo::Kind::Param, p->name, p->name_span, nullptr, p, uint32_t(m_.param_globals.size()), file},
                p->name_span);
            if (p->global >= 0) m_.param_globals.push_back(uint32_t(p->global));
        } else if (auto* f = std::get_if<FnDecl>(&item)) {
            auto it = fn_by_name_.find(f->name);
            if (it == fn_by_name_.end() || m_.fns[it->second] != f) return; // a rejected redefinition
            begin_frame();
            current_fn_ = int(it->second);
            std::set<std::string> names;
            for (FnParam& prm : f->params) {
                if (!names.insert(prm.name).second) diags_.error(prm.span, "duplicate parameter '" + prm.name + "'");
                prm.slot = next_slot_++;
                locals_.push_back({prm.name, prm.slot});
            }
            resolve_expr(*f->body);
            current_fn_ = -1;
        } else if (auto* s = std::get_if<SurfaceDecl>(&item)) {
            begin_frame();
            resolve_expr(*s->value);
            if (m_.surface && surface_file_ == file) {
                diags_.error(s->span, "a second 'surface' declaration (a file defines one surface)");
                diags_.note(m_.surface->span, "the first is here");
            } else {
                m_.surface = s;
                surface_file_ = file;
            }
        } else if (auto* b = std::get_if<SettingsBlock>(&item)) {
            for (const SettingsBlock* prev : m_.settings) {
                if (prev->kind == b->kind || (is_bounds(prev->kind) && is_bounds(b->kind))) {
                    diags_.error(b->span, std::string("a second '") + (is_bounds(b->kind) ? "bounds" : settings_name(b->kind)) +
                                              "' block");
                    diags_.note(prev->span, "the first is here");
                }
            }
            m_.settings.push_back(b);
            std::vector<SettingSpec> schema = settings_schema(b->kind);
            std::map<std::string, Span> seen;
            for (Setting& s : b->fields) {
                begin_frame();
                resolve_expr(*s.value);
                bool known = false;
                std::vector<std::string> keys;
                for (const SettingSpec& sp : schema) {
                    keys.push_back(sp.key);
                    if (s.key == sp.key) known = true;
                }
                if (!known) {
                    std::string msg = "unknown setting '" + s.key + "' in '" + settings_name(b->kind) + "'";
                    std::string best = closest_name(s.key, keys);
                    if (!best.empty()) msg += "; did you mean '" + best + "'?";
                    else {
                        msg += " (it takes";
                        for (size_t i = 0; i < keys.size(); i++) msg += (i ? ", " : " ") + keys[i];
                        msg += ")";
                    }
                    diags_.error(s.key_span, msg);
                }
                std::string canon = s.key == "colour" ? "color" : s.key;
                auto [it, fresh] = seen.emplace(canon, s.key_span);
                if (!fresh) {
                    diags_.error(s.key_span, "setting '" + s.key + "' is given twice");
                    diags_.note(it->second, "first given here");
                }
            }
        }
    }

    static bool is_bounds(SettingsBlock::Kind k) {
        return k == SettingsBlock::Kind::BoundsSphere || k == SettingsBlock::Kind::BoundsBox;
    }

    std::vector<std::string> visible_value_names() const {
        std::vector<std::string> names;
        for (const Local& l : locals_) names.push_back(l.name);
        for (auto& [n, i] : global_by_name_) names.push_back(n);
        for (const char* p : kPointNames) names.push_back(p);
        return names;
    }
    std::vector<std::string> visible_fn_names() const {
        std::vector<std::string> names;
        for (auto& [n, i] : fn_by_name_) names.push_back(n);
        for (const BuiltinInfo& b : all_builtins()) names.push_back(b.name);
        return names;
    }

    const Local* find_local(const std::string& n) const {
        for (size_t i = locals_.size(); i-- > 0;)
            if (locals_[i].name == n) return &locals_[i];
        return nullptr;
    }

    void resolve_name(Expr& e) {
        if (const Local* l = find_local(e.name)) {
            e.ref = {Ref::Kind::Local, l->slot};
            return;
        }
        auto g = global_by_name_.find(e.name);
        if (g != global_by_name_.end()) {
            e.ref = {Ref::Kind::Global, g->second};
            return;
        }
        for (uint32_t k = 0; k < 4; k++) {
            if (e.name == kPointNames[k]) {
                e.ref = {Ref::Kind::Point, k};
                return;
            }
        }
        if (fn_by_name_.count(e.name) || find_builtin(e.name)) {
            diags_.error(e.span, "'" + e.name + "' is a function: call it with its arguments, e.g. " + e.name + "(...)");
            return;
        }
        std::string msg = "unknown name '" + e.name + "'";
        std::string best = closest_name(e.name, visible_value_names());
        if (!best.empty()) msg += "; did you mean '" + best + "'?";
        diags_.error(e.span, msg);
        auto later = later_globals_.find(e.name);
        if (later != later_globals_.end())
            diags_.note(later->second, "'" + e.name + "' is declared later, here; declare it before its use");
    }

    // Functions and values live in separate namespaces: a call looks up functions only.
    void resolve_call(Expr& e) {
        size_t n = e.args.size();
        auto f = fn_by_name_.find(e.name);
        if (f != fn_by_name_.end()) {
            const FnDecl* fd = m_.fns[f->second];
            e.ref = {Ref::Kind::Function, f->second};
            if (n != fd->params.size()) {
                diags_.error(e.span, "'" + e.name + "' takes " + std::to_string(fd->params.size()) + " argument" +
                                         (fd->params.size() == 1 ? "" : "s") + ", but " + std::to_string(n) +
                                         (n == 1 ? " was" : " were") + " given");
                diags_.note(fd->name_span, "'" + e.name + "' is defined here");
                e.ref = {};
            }
            if (current_fn_ >= 0) calls_[current_fn_].push_back({f->second, e.name_span});
            return;
        }
        if (const BuiltinInfo* b = find_builtin(e.name)) {
            e.ref = {Ref::Kind::Builtin, uint32_t(b->id)};
            if (int(n) < b->min_args || int(n) > b->max_args) {
                std::string want = b->min_args == b->max_args ? std::to_string(b->min_args)
                                                              : std::to_string(b->min_args) + " to " + std::to_string(b->max_args);
                diags_.error(e.span, "'" + e.name + "' takes " + want + " argument" + (b->max_args == 1 ? "" : "s") +
                                         ", but " + std::to_string(n) + (n == 1 ? " was" : " were") + " given (" +
                                         b->signature + ")");
                e.ref = {};
            }
            return;
        }
        if (find_local(e.name) || global_by_name_.count(e.name)) {
            diags_.error(e.name_span, "'" + e.name + "' is a value, not a function");
            return;
        }
        std::string msg = "unknown function '" + e.name + "'";
        std::string best = closest_name(e.name, visible_fn_names());
        if (!best.empty()) msg += "; did you mean '" + best + "'?";
        diags_.error(e.name_span, msg);
    }

    void resolve_expr(Expr& e) {
        switch (e.kind) {
        case Expr::Kind::Number: return;
        case Expr::Kind::Name: resolve_name(e); return;
        case Expr::Kind::Call:
            for (ExprPtr& a : e.args) resolve_expr(*a);
            resolve_call(e);
            return;
        case Expr::Kind::Member:
            resolve_expr(*e.args[0]);
            if (e.name != "x" && e.name != "y" && e.name != "z")
                diags_.error(e.name_span, "unknown component '" + e.name + "': a vec3 has x, y and z");
            return;
        case Expr::Kind::Block: {
            size_t mark = locals_.size();
            std::set<std::string> here;
            for (LetDecl& l : e.lets) {
                resolve_expr(*l.value);
                if (!here.insert(l.name).second) {
                    diags_.error(l.name_span, "redefinition of '" + l.name + "' in the same block");
                }
                l.slot = next_slot_++;
                locals_.push_back({l.name, l.slot});
            }
            resolve_expr(*e.args[0]);
            locals_.resize(mark);
            return;
        }
        case Expr::Kind::Vector:
        case Expr::Kind::Unary:
        case Expr::Kind::Binary:
        case Expr::Kind::If:
            for (ExprPtr& a : e.args) resolve_expr(*a);
            return;
        }
    }

    // Rejects cycles in the call graph of functions (direct or mutual recursion).
    void check_recursion() {
        size_t n = m_.fns.size();
        std::vector<int> state(n, 0); // 0 new, 1 on the stack, 2 done
        std::vector<std::pair<uint32_t, Span>> stack;
        std::set<uint32_t> reported;
        std::function<void(uint32_t)> dfs = [&](uint32_t f) {
            state[f] = 1;
            for (auto& [callee, span] : calls_[f]) {
                if (state[callee] == 1) {
                    if (reported.insert(callee).second) {
                        if (f == callee) {
                            diags_.error(span, "recursive function '" + m_.fns[f]->name +
                                                   "' calls itself; recursion is not supported (functions are inlined)");
                        } else {
                            // the cycle: callee, along the DFS stack, to f, back to callee
                            size_t start = 0;
                            for (size_t i = 0; i < stack.size(); i++)
                                if (stack[i].first == callee) start = i;
                            std::string cycle;
                            for (size_t i = start; i < stack.size(); i++) cycle += m_.fns[stack[i].first]->name + " -> ";
                            cycle += m_.fns[f]->name + " -> " + m_.fns[callee]->name;
                            diags_.error(span, "recursion between functions: " + cycle +
                                                   "; recursion is not supported (functions are inlined)");
                        }
                        diags_.note(m_.fns[callee]->name_span, "'" + m_.fns[callee]->name + "' is defined here");
                    }
                } else if (state[callee] == 0) {
                    stack.push_back({f, span});
                    dfs(callee);
                    stack.pop_back();
                }
            }
            state[f] = 2;
        };
        for (uint32_t f = 0; f < n; f++)
            if (state[f] == 0) dfs(f);
    }
};

} // namespace

void resolve(Module& module, Diagnostics& diags) { Resolver(module, diags).run(); }

} // namespace isf
