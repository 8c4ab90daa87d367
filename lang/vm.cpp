#include "vm.hpp"

#include "diagnostics.hpp"
#include "source.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace isf {

bool is_vm_path(const std::string& path) {
    size_t n = path.size();
    return n > 3 && path[n - 3] == '.' && (path[n - 2] | 0x20) == 'v' && (path[n - 1] | 0x20) == 'm';
}

namespace {

// An opcode: how many operands it takes and the isf expression it becomes, with $0 and $1 standing for
// the isf names of the operands.  The expressions give the value Fidget's evaluator computes (its
// Rust f64 operations), except where a comment here says otherwise (lang/REFERENCE.md, section 12).
// An opcode with no expression is known but cannot be written with isf's built-ins: `why` says why.
struct Opcode {
    const char* name;
    int operands;
    const char* isf;
    const char* why;
};

constexpr const char* kNoInverseTrig = "isf has no inverse trigonometric functions";

const Opcode kOpcodes[] = {
    {"var-x", 0, "x", nullptr},
    {"var-y", 0, "y", nullptr},
    {"var-z", 0, "z", nullptr},
    {"const", 1, nullptr, nullptr}, // its operand is a number, not a name: translated on its own
    {"add", 2, "$0 + $1", nullptr},
    {"sub", 2, "$0 - $1", nullptr},
    {"mul", 2, "$0 * $1", nullptr},
    {"div", 2, "$0 / $1", nullptr},
    {"min", 2, "min($0, $1)", nullptr},
    {"max", 2, "max($0, $1)", nullptr},
    {"neg", 1, "-$0", nullptr},
    {"abs", 1, "abs($0)", nullptr},
    {"recip", 1, "1 / $0", nullptr},
    {"square", 1, "$0 * $0", nullptr}, // the simplifier makes it isf's square (a tight rAA rule)
    {"sqrt", 1, "sqrt($0)", nullptr}, // isf: 0 for a negative operand (Fidget: NaN)
    {"exp", 1, "exp($0)", nullptr},
    {"ln", 1, "log($0)", nullptr}, // isf: log(2^-1022) below 2^-1022 (Fidget: -inf or NaN)
    {"sin", 1, "sin($0)", nullptr},
    {"cos", 1, "cos($0)", nullptr},
    {"tan", 1, "sin($0) / cos($0)", nullptr}, // within a few ulps of C tan
    {"floor", 1, "floor($0)", nullptr},
    {"ceil", 1, "-floor(-$0)", nullptr},
    // Rust's round: half away from zero.  t - f is exact (the fraction bits of t), so no half is
    // misjudged as floor(t + 0.5) would (0.49999999999999994 + 0.5 rounds to 1); a zero keeps its sign,
    // a NaN stays NaN, and `* 0` keeps the gradient 0 there too.
    {"round", 1,
     "{ let t = abs($0); let f = floor(t); let r = if t - f >= 0.5 then f + 1 else f; "
     "if $0 < 0 then -r else if $0 > 0 then r else $0 * 0 }",
     nullptr},
    // Rust's partial_cmp as a number: -1, 0 or 1, NaN when unordered (then a - b is NaN).  Written so
    // that no branch is a NaN constant, which rAA would have to enclose as the whole real line.
    {"compare", 2, "if $0 < $1 then -1 else if $0 > $1 then 1 else if $0 == $1 then 0 else $0 - $1", nullptr},
    // Fidget's logic on numbers: 0 is false, anything else (NaN too) is true.
    {"not", 1, "if $0 == 0 then 1 else 0", nullptr},
    {"and", 2, "if $0 == 0 then $0 else $1", nullptr},
    {"or", 2, "if $0 != 0 then $0 else $1", nullptr},
    // Rust's rem_euclid, in [0, |b|): isf's mod (b fract(a / b), the sign of b) of |b|, equal up to the
    // rounding of a / b.
    {"mod", 2, "mod($0, abs($1))", nullptr},
    {"asin", 1, nullptr, kNoInverseTrig},
    {"acos", 1, nullptr, kNoInverseTrig},
    {"atan", 1, nullptr, kNoInverseTrig},
    {"atan2", 2, nullptr, kNoInverseTrig},
};

const Opcode* find_opcode(std::string_view name) {
    for (const Opcode& o : kOpcodes)
        if (name == o.name) return &o;
    return nullptr;
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

struct Token {
    std::string_view text;
    uint32_t begin; // byte offset in the file
    uint32_t end() const { return begin + uint32_t(text.size()); }
};

// 'text', for messages.
std::string quoted(std::string_view text) { return "'" + std::string(text) + "'"; }
// "; did you mean 'near'?", or "" without a candidate.
std::string suggestion(const std::string& near) { return near.empty() ? "" : "; did you mean '" + near + "'?"; }

// The whitespace-separated tokens of text[begin, end).
std::vector<Token> split_tokens(const std::string& text, uint32_t begin, uint32_t end) {
    std::vector<Token> out;
    uint32_t i = begin;
    while (i < end) {
        while (i < end && is_blank(text[i])) i++;
        uint32_t start = i;
        while (i < end && !is_blank(text[i])) i++;
        if (i > start) out.push_back({std::string_view(text).substr(start, i - start), start});
    }
    return out;
}

// A number as Rust's f64 parser (Fidget's) reads it: [+-] then inf, infinity or nan (any case), or
// digits with an optional fraction and exponent (`1`, `-2.5`, `.5`, `1.`, `1e-3`).  Overflow gives
// infinity and underflow zero or a subnormal, as in Rust.  No hexadecimal, no digit separators.
bool parse_number(std::string_view s, double& v) {
    size_t i = 0;
    bool negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
    std::string word;
    for (size_t k = i; k < s.size(); k++) word += char(s[k] | 0x20);
    if (word == "inf" || word == "infinity" || word == "nan") {
        const double inf = std::numeric_limits<double>::infinity();
        v = word == "nan" ? std::numeric_limits<double>::quiet_NaN() : negative ? -inf : inf;
        return true;
    }
    auto digits = [&] {
        size_t start = i;
        while (i < s.size() && s[i] >= '0' && s[i] <= '9') i++;
        return i - start;
    };
    size_t mantissa = digits();
    if (i < s.size() && s[i] == '.') {
        i++;
        mantissa += digits();
    }
    if (mantissa == 0) return false;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        i++;
        if (i < s.size() && (s[i] == '+' || s[i] == '-')) i++;
        if (digits() == 0) return false;
    }
    if (i != s.size()) return false;
    // strtod reads exactly this grammar (checked above) and rounds correctly, to inf on overflow.
    v = std::strtod(std::string(s).c_str(), nullptr);
    return true;
}

// A double as the shortest isf number that reads back as the same double (a non-finite one as the
// division that gives it: isf has no literal for it).
std::string isf_number(double v) {
    if (std::isnan(v)) return "0 / 0";
    if (std::isinf(v)) return v > 0 ? "1 / 0" : "-1 / 0";
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// A setting computed here (the camera), to 12 significant digits, with rounding noise (cos 90° is
// 6e-17) shown as 0.
std::string setting_number(double v) {
    if (std::fabs(v) < 1e-12) v = 0;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return buf;
}

std::string vec3(const double v[3]) {
    return "[" + setting_number(v[0]) + ", " + setting_number(v[1]) + ", " + setting_number(v[2]) + "]";
}

// The view of Fidget's 3D render (fidget-cli render3d): the screen cube [-1, 1]^3 (x right, y up, z
// towards the viewer) is mapped to the model by a perspective divide, a scale of 1/scale and the
// rotations pitch (about x), roll (about z) and yaw (about y), in degrees, applied in that order.
struct View {
    double scale = 1, pitch = 0, yaw = 0, roll = 0;
    uint32_t line = 0;   // the line of the settings comment (0: none)
    std::string options; // the options of that comment, as read
};

// Fidget's default perspective strength: screen (x, y, z) is the model point (x, y, z) / (1 + 0.3 z),
// a pinhole at distance 1/0.3 with the image plane through the origin spanning [-1, 1] (before the
// scale).  The same pinhole here frames the model as Fidget's orthographic view does at the origin.
constexpr double kPerspective = 0.3;

// v rotated as Fidget rotates the screen into the model.
void rotate(const View& view, const double in[3], double out[3]) {
    const double deg = std::acos(-1.0) / 180;
    double x = in[0], y = in[1], z = in[2], c, s, t;
    c = std::cos(view.pitch * deg), s = std::sin(view.pitch * deg); // about x
    t = c * y - s * z, z = s * y + c * z, y = t;
    c = std::cos(view.roll * deg), s = std::sin(view.roll * deg); // about z
    t = c * x - s * y, y = s * x + c * y, x = t;
    c = std::cos(view.yaw * deg), s = std::sin(view.yaw * deg); // about y
    t = c * x + s * z, z = -s * x + c * z, x = t;
    out[0] = x, out[1] = y, out[2] = z;
}

// The isf after the last line: the surface and the scene.
std::string scene_text(const View& view, const std::string& surface, bool cut) {
    const double back[3] = {0, 0, 1 / (kPerspective * view.scale)}, up_screen[3] = {0, 1, 0};
    const double light_screen[3] = {-0.5, 0.7, 0.6}; // from the upper left, in front: as isf's default light
    double eye[3], up[3], light[3];
    rotate(view, back, eye);
    rotate(view, up_screen, up);
    rotate(view, light_screen, light);
    const double fov = 2 * std::atan(kPerspective) * 180 / std::acos(-1.0);
    const double radius = std::sqrt(3.0) / view.scale;
    std::string s = "// isf: the surface is the last clause; the view is Fidget's";
    if (view.line) s += ", with the settings of line " + std::to_string(view.line) + " (" + view.options + ")";
    else s += " default";
    s += cut ? "\n// (lang/REFERENCE.md, \"Peer models (.vm)\"); the model is cut at the cube that Fidget renders.\n"
             : "\n// (lang/REFERENCE.md, \"Peer models (.vm)\"); the bounds hold the cube that Fidget renders.\n";
    // the screen cube [-1, 1]^3 in the model: |p . R e_i| <= 1 / S on each of the three rotated axes
    const double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, ez[3] = {0, 0, 1};
    double ax[3], ay[3], az[3];
    rotate(view, ex, ax);
    rotate(view, ey, ay);
    rotate(view, ez, az);
    if (cut)
        s += "surface = max(" + surface + ", max(max(abs(dot(p, " + vec3(ax) + ")), abs(dot(p, " + vec3(ay) +
             "))), abs(dot(p, " + vec3(az) + "))) - " + setting_number(1 / view.scale) + ");\n";
    else
        s += "surface = " + surface + ";\n";
    s += "camera { eye = " + vec3(eye) + "; target = [0, 0, 0]; up = " + vec3(up) +
         "; fov = " + setting_number(fov) + "; }\n";
    s += "light { direction = " + vec3(light) + "; }\n";
    s += "image { width = 800; height = 600; }\n";
    s += "bounds sphere { center = [0, 0, 0]; radius = " + setting_number(radius) + "; }\n";
    return s;
}

class Translator {
  public:
    Translator(const std::string& name, const std::string& text, bool cut)
        : text_(text), file_(sm_.add(name, text)), cut_(cut) {}

    bool run(std::string& out, std::string& error) {
        collect_lines();
        collect_definitions();
        std::string last;
        for (uint32_t n = 1; n <= lines_.size(); n++) {
            auto [begin, end] = lines_[n - 1];
            std::vector<Token> toks = split_tokens(text_, begin, end);
            if (toks.empty()) {
                out += "\n";
            } else if (toks[0].text[0] == '#') {
                uint32_t after = toks[0].begin + 1;
                if (!settings_comment(n, after, end)) break;
                out += "//" + text_.substr(after, end - after) + "\n";
            } else {
                std::string expr;
                if (!clause(n, toks, expr)) break;
                last = defs_.at(std::string(toks[0].text)).isf;
                out += "let " + last + " = " + expr + ";\n";
            }
        }
        if (!error_.empty()) {
            error = error_;
            return false;
        }
        if (last.empty()) {
            fail(0, 0, "no clauses: a .vm file has one clause 'ID OPCODE OPERANDS...' per line, the last "
                       "being the value");
            error = error_;
            return false;
        }
        out += scene_text(view_, last, cut_);
        return true;
    }

  private:
    struct Def {
        uint32_t line; // where it is defined (the first time)
        std::string isf;
    };

    // The lines, as [begin, end) without the line break ("\n" or "\r\n").
    void collect_lines() {
        uint32_t start = 0, size = uint32_t(text_.size());
        while (start < size) {
            uint32_t nl = start;
            while (nl < size && text_[nl] != '\n') nl++;
            uint32_t end = nl > start && text_[nl - 1] == '\r' ? nl - 1 : nl;
            lines_.push_back({start, end});
            start = nl + 1;
        }
    }

    // Every clause's name and the line of its first definition, so that a name used too early can be
    // told from one that is not defined at all.
    void collect_definitions() {
        for (uint32_t n = 1; n <= lines_.size(); n++) {
            std::vector<Token> toks = split_tokens(text_, lines_[n - 1].first, lines_[n - 1].second);
            if (toks.empty() || toks[0].text[0] == '#') continue;
            std::string id(toks[0].text);
            if (!defs_.count(id)) defs_[id] = {n, isf_name(id, n)};
        }
    }

    // `v` and the name when it is made of letters, digits and '_' (`_1a` is `v_1a`): no keyword, point
    // name or prelude value starts with `v`.  Otherwise `line` and the line number, which no such name
    // can be, and which is unique, as a line defines one name.
    static std::string isf_name(const std::string& id, uint32_t line) {
        for (char c : id) {
            bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
            if (!ok) return "line" + std::to_string(line);
        }
        return "v" + id;
    }

    bool fail(uint32_t begin, uint32_t end, std::string message) {
        Diagnostic d{Severity::Error, {file_, begin, end}, std::move(message), {}};
        error_ = format_diagnostic(sm_, d);
        return false;
    }
    bool fail(const Token& t, std::string message) { return fail(t.begin, t.end(), std::move(message)); }

    // Translates the clause on line n into expr.
    bool clause(uint32_t n, const std::vector<Token>& toks, std::string& expr) {
        const Token& id = toks[0];
        const Def& def = defs_.at(std::string(id.text));
        if (def.line != n)
            return fail(id, quoted(id.text) + " is defined twice (first on line " + std::to_string(def.line) + ")");
        if (toks.size() < 2) return fail(id.end(), id.end(), "expected an opcode after " + quoted(id.text));
        const Token& op_tok = toks[1];
        const Opcode* op = find_opcode(op_tok.text);
        if (!op) {
            std::vector<std::string> names;
            for (const Opcode& o : kOpcodes) names.push_back(o.name);
            return fail(op_tok, "unknown opcode " + quoted(op_tok.text) + suggestion(closest_name(op_tok.text, names)));
        }
        if (op->why) return fail(op_tok, "the opcode " + quoted(op->name) + " is not supported: " + op->why);
        const size_t want = size_t(op->operands), given = toks.size() - 2;
        if (given != want) {
            std::string takes = want == 0 ? "no operands" : std::to_string(want) + (want == 1 ? " operand" : " operands");
            std::string msg = quoted(op->name) + " takes " + takes + ", but " + std::to_string(given) +
                              (given == 1 ? " was" : " were") + " given";
            // too few: at the opcode; too many: at the first extra operand
            return fail(given < want ? op_tok : toks[2 + want], msg);
        }
        if (!op->isf) { // const
            double v;
            if (!parse_number(toks[2].text, v)) return fail(toks[2], quoted(toks[2].text) + " is not a number");
            expr = isf_number(v);
            return true;
        }
        std::string operands[2];
        for (size_t k = 0; k < want; k++) {
            const Token& t = toks[2 + k];
            auto it = defs_.find(std::string(t.text));
            if (it == defs_.end()) {
                std::vector<std::string> above;
                for (const auto& [other, d] : defs_)
                    if (d.line < n) above.push_back(other);
                return fail(t, "unknown name " + quoted(t.text) + suggestion(closest_name(t.text, above)));
            }
            if (it->second.line == n) return fail(t, quoted(t.text) + " is used in its own definition");
            if (it->second.line > n)
                return fail(t, quoted(t.text) + " is used before its definition on line " +
                                   std::to_string(it->second.line) + " (a clause may use only the clauses above it)");
            operands[k] = it->second.isf;
        }
        for (const char* c = op->isf; *c; c++) {
            if (c[0] == '$' && (c[1] == '0' || c[1] == '1')) expr += operands[*++c - '0'];
            else expr += *c;
        }
        return true;
    }

    // A comment "# Recommended [render] settings: OPTIONS" (any case) sets the view; others are kept as
    // they are.  text_[begin, end) is the comment after its '#'.
    bool settings_comment(uint32_t n, uint32_t begin, uint32_t end) {
        std::vector<Token> words = split_tokens(text_, begin, end);
        auto is = [](std::string_view t, std::string_view lower) {
            if (t.size() != lower.size()) return false;
            for (size_t i = 0; i < t.size(); i++)
                if ((t[i] | 0x20) != lower[i]) return false;
            return true;
        };
        size_t i = 0;
        if (i >= words.size() || !is(words[i++].text, "recommended")) return true;
        if (i < words.size() && is(words[i].text, "render")) i++;
        if (i >= words.size()) return true;
        // "settings:" or "settings :"; the options may follow the colon without a space
        uint32_t options_at;
        std::string_view w = words[i].text;
        if (w.size() >= 9 && is(w.substr(0, 8), "settings") && w[8] == ':')
            options_at = words[i].begin + 9;
        else if (is(w, "settings") && i + 1 < words.size() && words[i + 1].text[0] == ':')
            options_at = words[i + 1].begin + 1;
        else
            return true;
        if (view_.line)
            return fail(begin - 1, end, "a second settings comment (the first is on line " + std::to_string(view_.line) + ")");
        View view;
        view.line = n;
        std::vector<Token> opts = split_tokens(text_, options_at, end);
        bool seen[4] = {false, false, false, false};
        const char* const names[4] = {"--scale", "--pitch", "--yaw", "--roll"};
        double* values[4] = {&view.scale, &view.pitch, &view.yaw, &view.roll};
        for (size_t k = 0; k < opts.size(); k += 2) {
            const Token& o = opts[k];
            int which = -1;
            for (int j = 0; j < 4; j++)
                if (o.text == names[j]) which = j;
            if (which < 0) {
                std::string near = closest_name(o.text, std::vector<std::string>(names, names + 4));
                return fail(o, "unknown option " + quoted(o.text) + " in the settings comment" + suggestion(near) +
                                   " (isf takes --scale, --pitch, --yaw and --roll)");
            }
            if (seen[which]) return fail(o, quoted(o.text) + " is given twice");
            seen[which] = true;
            std::string what = which == 0 ? "a positive number" : "a number of degrees";
            if (k + 1 >= opts.size()) return fail(o, quoted(o.text) + " needs " + what);
            const Token& t = opts[k + 1];
            double v;
            if (!parse_number(t.text, v) || !std::isfinite(v) || (which == 0 && !(v > 0)))
                return fail(t, quoted(o.text) + " needs " + what + ", not " + quoted(t.text));
            *values[which] = v;
            view.options += (view.options.empty() ? "" : " ") + std::string(o.text) + " " + std::string(t.text);
        }
        view_ = view;
        return true;
    }

    const std::string& text_;
    SourceManager sm_; // for the diagnostic: line, column, the source line and a caret
    uint32_t file_;
    std::vector<std::pair<uint32_t, uint32_t>> lines_;
    std::unordered_map<std::string, Def> defs_;
    View view_;
    std::string error_;
    bool cut_;
};

} // namespace

bool vm_to_isf(const std::string& name, const std::string& text, std::string& isf_out, std::string& error, bool cut) {
    isf_out.clear();
    error.clear();
    Translator t(name, text, cut);
    std::string out;
    if (!t.run(out, error)) return false;
    isf_out = std::move(out);
    return true;
}

} // namespace isf
