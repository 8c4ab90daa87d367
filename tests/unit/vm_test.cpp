// Peer models in the .vm format (lang/vm.hpp): every opcode's value, through the isf compiler and the
// reference interpreter, against the operation as Fidget computes it; the errors, at their line and
// column; comments, blank lines and line numbers kept; constants, names, and the view.
#include <catch2/catch.hpp>

#include "support.hpp"

#include "lang/vm.hpp"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using namespace isf;
using isf::test::compile_ok;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

std::string translate(const std::string& vm, const std::string& name = "t.vm") {
    std::string isf, err;
    INFO(vm);
    INFO(err);
    bool ok = vm_to_isf(name, vm, isf, err, /*cut=*/false); // the clauses' values, not cut at the view
    INFO(err);
    REQUIRE(ok);
    CHECK(err.empty());
    return isf;
}

// The error of vm (it must not translate): the whole diagnostic.
std::string translate_error(const std::string& vm) {
    std::string isf = "untouched", err;
    INFO(vm);
    REQUIRE_FALSE(vm_to_isf("t.vm", vm, isf, err));
    CHECK(isf.empty());
    REQUIRE(!err.empty());
    CHECK(err.back() == '\n');
    return err;
}

// The first line of the error of vm: "t.vm:LINE:COL: error: MESSAGE".
std::string error_line(const std::string& vm) {
    std::string e = translate_error(vm);
    return e.substr(0, e.find('\n'));
}

std::vector<std::string> lines(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

// A translated and compiled model, evaluated by the reference interpreter.
struct Model {
    std::unique_ptr<FrontendResult> r;
    explicit Model(const std::string& vm) : r(compile_ok(translate(vm), "t.vm")) {}
    PointGrad at(double x, double y = 0, double z = 0) const {
        double p[3] = {x, y, z};
        std::vector<double> params = isf::test::default_params(r->graph);
        return Interpreter(r->graph).point(p, params.data());
    }
    double value(double x, double y = 0, double z = 0) const { return at(x, y, z).value; }
};

// The same double: NaN matches NaN, +0 and -0 differ.
bool same(double a, double b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof a) == 0;
}

// Fidget's operations (Rust's f64), as its evaluator computes them.
double rust_compare(double a, double b) { return a < b ? -1 : a > b ? 1 : a == b ? 0 : kNaN; }
double rust_rem_euclid(double a, double b) {
    double r = std::fmod(a, b);
    return r < 0 ? r + std::fabs(b) : r;
}

const double kOperands[] = {0.3, -1.7, 2.5, -2.5, 0.5, -0.5, 0.0, -0.0, 0.49999999999999994, -3.75, 7, 1e20, kNaN};

} // namespace

TEST_CASE("vm: unary opcodes give Fidget's values", "[unit][vm]") {
    struct Case {
        const char* op;
        std::function<double(double)> f;
    };
    const Case cases[] = {
        {"neg", [](double a) { return -a; }},
        {"abs", [](double a) { return std::fabs(a); }},
        {"recip", [](double a) { return 1 / a; }},
        {"square", [](double a) { return a * a; }},
        {"exp", [](double a) { return std::exp(a); }},
        {"sin", [](double a) { return std::sin(a); }},
        {"cos", [](double a) { return std::cos(a); }},
        {"floor", [](double a) { return std::floor(a); }},
        {"ceil", [](double a) { return std::ceil(a); }},
        {"round", [](double a) { return std::round(a); }}, // C's round, like Rust's: half away from zero
        {"not", [](double a) { return a == 0 ? 1.0 : 0.0; }},
    };
    for (const Case& c : cases) {
        Model m(std::string("_0 var-x\n_1 ") + c.op + " _0\n");
        for (double a : kOperands) {
            INFO(c.op << " " << a);
            CHECK(same(m.value(a), c.f(a)));
        }
    }
    // round: halves away from zero, and no half misjudged
    Model round("_0 var-x\n_1 round _0\n");
    for (double a : {2.5, -2.5, 1.5, 0.5, -0.5, 4503599627370495.5, 4503599627370497.0, 1e300, -kInf})
        CHECK(same(round.value(a), std::round(a)));
    CHECK(round.at(2.3).grad[0] == 0);
    CHECK(round.at(0.0).grad[0] == 0);
    CHECK(Model("_0 var-x\n_1 ceil _0\n").at(2.3).grad[0] == 0);
}

TEST_CASE("vm: sqrt, ln and tan agree with Fidget on their domains, and isf's edges are documented", "[unit][vm]") {
    Model sqrt_m("_0 var-x\n_1 sqrt _0\n"), ln("_0 var-x\n_1 ln _0\n"), tan("_0 var-x\n_1 tan _0\n");
    for (double a : {0.0, 0.3, 2.5, 1e-310, 1e20, 7.0}) {
        CHECK(same(sqrt_m.value(a), std::sqrt(a)));
        if (a >= DBL_MIN) CHECK(same(ln.value(a), std::log(a)));
    }
    // isf's sqrt and log are defined everywhere (lang/REFERENCE.md, section 7): Fidget gives NaN or -inf
    CHECK(sqrt_m.value(-1) == 0);
    CHECK(ln.value(0) == std::log(DBL_MIN));
    CHECK(ln.value(-1) == std::log(DBL_MIN));
    // tan as sin / cos: within a few ulps of C tan
    for (double a : {0.3, -1.2, 1.5, 3.0, -7.25, 100.0})
        CHECK(tan.value(a) == Approx(std::tan(a)).epsilon(1e-14));
    CHECK(same(tan.value(0.0), 0.0));
}

TEST_CASE("vm: binary opcodes give Fidget's values", "[unit][vm]") {
    struct Case {
        const char* op;
        std::function<double(double, double)> f;
    };
    const Case cases[] = {
        {"add", [](double a, double b) { return a + b; }},
        {"sub", [](double a, double b) { return a - b; }},
        {"mul", [](double a, double b) { return a * b; }},
        {"div", [](double a, double b) { return a / b; }},
        {"min", [](double a, double b) { return std::fmin(a, b); }},
        {"max", [](double a, double b) { return std::fmax(a, b); }},
        {"compare", rust_compare},
        {"and", [](double a, double b) { return a == 0 ? a : b; }},
        {"or", [](double a, double b) { return a != 0 ? a : b; }},
    };
    const double pairs[][2] = {{0.3, -1.7}, {2.5, 2.5}, {-2.5, 0.75}, {0, 3}, {-7.25, 3}, {1e-3, 4}, {5, -3},
                               {0, 0},     {kNaN, 2},  {2, kNaN},    {kNaN, 0}, {kInf, kInf}, {-kInf, 1}};
    for (const Case& c : cases) {
        Model m(std::string("_0 var-x\n_1 var-y\n_2 ") + c.op + " _0 _1\n");
        for (const auto& pr : pairs) {
            INFO(c.op << " " << pr[0] << " " << pr[1]);
            CHECK(same(m.value(pr[0], pr[1]), c.f(pr[0], pr[1])));
        }
    }
    // mod is Rust's rem_euclid, in [0, |b|), up to the rounding of isf's mod (b fract(a / b))
    Model mod("_0 var-x\n_1 var-y\n_2 mod _0 _1\n");
    for (const auto& pr : pairs) {
        if (!std::isfinite(pr[0]) || !std::isfinite(pr[1]) || pr[1] == 0) continue;
        INFO(pr[0] << " mod " << pr[1]);
        CHECK(mod.value(pr[0], pr[1]) == Approx(rust_rem_euclid(pr[0], pr[1])).margin(1e-14));
    }
    CHECK(std::isnan(mod.value(1, 0)));
}

TEST_CASE("vm: var-x, var-y, var-z and const", "[unit][vm]") {
    Model m("_0 var-x\n_1 var-y\n_2 var-z\n_3 const 10\n_4 mul _1 _3\n_5 const 100\n_6 mul _2 _5\n_7 add _0 _4\n_8 add _7 _6\n");
    CHECK(m.value(1, 2, 3) == 321);
    PointGrad g = m.at(1, 2, 3);
    CHECK(g.grad[0] == 1);
    CHECK(g.grad[1] == 10);
    CHECK(g.grad[2] == 100);

    // constants as Rust reads them, each exactly
    struct C {
        const char* text;
        double value;
    };
    const C constants[] = {{"0.1", 0.1},   {"-2.5", -2.5}, {"+2", 2},        {".5", 0.5},     {"5.", 5},
                           {"1e3", 1000},  {"2E-2", 0.02}, {"-0", -0.0},     {"1e-320", 1e-320}, {"1e400", kInf},
                           {"-inf", -kInf}, {"Infinity", kInf}, {"NaN", kNaN}, {"1.7976931348623157e308", DBL_MAX},
                           {"3.141592653589793", 3.141592653589793}, {"007", 7}};
    for (const C& c : constants) {
        INFO(c.text);
        CHECK(same(Model(std::string("_0 const ") + c.text + "\n").value(0), c.value));
    }
}

TEST_CASE("vm: the tangle cube", "[unit][vm]") {
    const std::string vm = "# The tangle cube: x^4 - 5x^2 + y^4 - 5y^2 + z^4 - 5z^2 + 11.8\n"
                           "_x var-x\n_y var-y\n_z var-z\n"
                           "_x2 square _x\n_x4 square _x2\n_y2 square _y\n_y4 square _y2\n_z2 square _z\n_z4 square _z2\n"
                           "_5 const 5\n_x2_5 mul _x2 _5\n_y2_5 mul _y2 _5\n_z2_5 mul _z2 _5\n"
                           "_s0 sub _x4 _x2_5\n_s1 add _s0 _y4\n_s2 sub _s1 _y2_5\n_s3 add _s2 _z4\n_s4 sub _s3 _z2_5\n"
                           "_c const 11.8\n_out add _s4 _c\n";
    Model m(vm);
    auto f = [](double x, double y, double z) {
        return std::pow(x, 4) - 5 * x * x + std::pow(y, 4) - 5 * y * y + std::pow(z, 4) - 5 * z * z + 11.8;
    };
    for (auto p : {std::array<double, 3>{0, 0, 0}, {1, 2, 3}, {-1.5, 0.25, 2}, {2.2, -2.2, 0.1}, {0.5, 1.5, -2.5}}) {
        PointGrad g = m.at(p[0], p[1], p[2]);
        CHECK(g.value == Approx(f(p[0], p[1], p[2])).margin(1e-12));
        CHECK(g.grad[0] == Approx(4 * std::pow(p[0], 3) - 10 * p[0]).margin(1e-12));
    }
    // hollow in the middle, solid towards the corners, nothing far out
    CHECK(m.value(0, 0, 0) > 0);
    CHECK(m.value(1.6, 1.6, 1.6) < 0);
    CHECK(m.value(3, 3, 3) > 0);
    // 21 clauses and a comment: the graph keeps what CSE leaves (x^2, x^4, ...), nothing more
    CHECK(m.r->graph.size() < 30);
}

TEST_CASE("vm: line numbers, comments and blank lines are kept", "[unit][vm]") {
    const std::string vm = "# a comment\n\n_0 var-x\r\n  _1\tconst 2.5  \n#another\n_2 mul _0 _1";
    std::vector<std::string> isf = lines(translate(vm));
    REQUIRE(isf.size() > 6);
    CHECK(isf[0] == "// a comment");
    CHECK(isf[1] == "");
    CHECK(isf[2] == "let v_0 = x;");
    CHECK(isf[3] == "let v_1 = 2.5;");
    CHECK(isf[4] == "//another");
    CHECK(isf[5] == "let v_2 = v_0 * v_1;");
    CHECK(isf[6].rfind("// isf: ", 0) == 0);
    CHECK(std::count(isf.begin(), isf.end(), "surface = v_2;") == 1);

    // so a diagnostic of the isf compiler (here: an invalid UTF-8 byte in a comment, which the
    // translation passes through) names the .vm file and its line
    auto r = compile_source("t.vm", translate("_0 var-x\n\n# bad \xff byte\n_1 neg _0\n"));
    REQUIRE_FALSE(r->ok);
    CHECK(r->messages().rfind("t.vm:3:", 0) == 0);
}

TEST_CASE("vm: the isf of a small model, whole", "[unit][vm]") {
    CHECK(translate("_0 var-x\n_1 square _0\n_2 sub _1 _0\n") ==
          "let v_0 = x;\n"
          "let v_1 = v_0 * v_0;\n"
          "let v_2 = v_1 - v_0;\n"
          "// isf: the surface is the last clause; the view is Fidget's default\n"
          "// (lang/REFERENCE.md, \"Peer models (.vm)\"); the bounds hold the cube that Fidget renders.\n"
          "surface = v_2;\n"
          "camera { eye = [0, 0, 3.33333333333]; target = [0, 0, 0]; up = [0, 1, 0]; fov = 33.398488468; }\n"
          "light { direction = [-0.5, 0.7, 0.6]; }\n"
          "image { width = 800; height = 600; }\n"
          "bounds sphere { center = [0, 0, 0]; radius = 1.73205080757; }\n");
}

TEST_CASE("vm: names", "[unit][vm]") {
    // any token is a name; those of letters, digits and '_' keep it, others are named by their line
    std::string isf = translate("x var-x\n0x600000b90000 var-y\na.b add x 0x600000b90000\nmxy max a.b x\n");
    std::vector<std::string> l = lines(isf);
    CHECK(l[0] == "let vx = x;");
    CHECK(l[1] == "let v0x600000b90000 = y;");
    CHECK(l[2] == "let line3 = vx + v0x600000b90000;");
    CHECK(l[3] == "let vmxy = max(line3, vx);");
    CHECK(Model("x var-x\ny var-y\na.b add x y\nmxy max a.b x\n").value(1, 2) == 3);
    // names that are isf keywords, point names or prelude values are fine
    CHECK(Model("p var-x\npi const 2\nlet mul p pi\nsurface add let p\n").value(3) == 9);
}

TEST_CASE("vm: errors at their line and column", "[unit][vm]") {
    CHECK(error_line("_0 var-x\n_1 frob _0\n") == "t.vm:2:4: error: unknown opcode 'frob'");
    CHECK(error_line("_0 var-x\n_1 sqr _0\n") == "t.vm:2:4: error: unknown opcode 'sqr'; did you mean 'sqrt'?");
    CHECK(error_line("_0 var-x\n_1 atan2 _0 _0\n") ==
          "t.vm:2:4: error: the opcode 'atan2' is not supported: isf has no inverse trigonometric functions");
    for (const char* op : {"asin", "acos", "atan"})
        CHECK(error_line(std::string("_0 var-x\n_1 ") + op + " _0\n") ==
              std::string("t.vm:2:4: error: the opcode '") + op + "' is not supported: isf has no inverse trigonometric functions");
    CHECK(error_line("_0 var-x\n_1 add _0\n") == "t.vm:2:4: error: 'add' takes 2 operands, but 1 was given");
    CHECK(error_line("_0 var-x\n_1 neg _0 _0\n") == "t.vm:2:11: error: 'neg' takes 1 operand, but 2 were given");
    CHECK(error_line("_0 var-x _1\n") == "t.vm:1:10: error: 'var-x' takes no operands, but 1 was given");
    CHECK(error_line("_0 const\n") == "t.vm:1:4: error: 'const' takes 1 operand, but 0 were given");
    CHECK(error_line("_0 var-x\n_1\n") == "t.vm:2:3: error: expected an opcode after '_1'");
    CHECK(error_line("_0 add _1 _1\n_1 var-x\n") ==
          "t.vm:1:8: error: '_1' is used before its definition on line 2 (a clause may use only the clauses above it)");
    CHECK(error_line("_0 neg _0\n") == "t.vm:1:8: error: '_0' is used in its own definition");
    CHECK(error_line("_0 var-x\n_1 neg _9\n") == "t.vm:2:8: error: unknown name '_9'; did you mean '_0'?");
    CHECK(error_line("_0 var-x\n# c\n_0 var-y\n") == "t.vm:3:1: error: '_0' is defined twice (first on line 1)");
    for (const char* bad : {"1.2.3", "0x10", "1e", "1_000", "abc", "--1", "1e+", "."}) {
        INFO(bad);
        CHECK(error_line(std::string("_0 var-x\n_1 const ") + bad + "\n") ==
              std::string("t.vm:2:10: error: '") + bad + "' is not a number");
    }
    // the first problem is the one reported
    CHECK(error_line("_0 var-x\n_1 frob\n_2 neg _7\n") == "t.vm:2:4: error: unknown opcode 'frob'");
    // columns count code points; a tab is one
    CHECK(error_line("\t_0 frob\n") == "t.vm:1:5: error: unknown opcode 'frob'");
    CHECK(error_line("_é var-x\n_1 neg _é _é\n") == "t.vm:2:11: error: 'neg' takes 1 operand, but 2 were given");
    // a file without a clause
    for (const char* empty : {"", "\n\n", "# only a comment\n", "   \n# x\n"})
        CHECK(error_line(empty) ==
              "t.vm:1:1: error: no clauses: a .vm file has one clause 'ID OPCODE OPERANDS...' per line, the last being the value");
    // the diagnostic shows the line and a caret, as the compiler's do
    CHECK(translate_error("_0 var-x\n_1 frob _0\n") == "t.vm:2:4: error: unknown opcode 'frob'\n_1 frob _0\n   ^~~~\n");
}

TEST_CASE("vm: the view", "[unit][vm]") {
    const double fov = 2 * std::atan(0.3) * 180 / M_PI;
    auto near = [](const Vec3d& a, std::array<double, 3> b) {
        for (int i = 0; i < 3; i++)
            if (std::fabs(a[i] - b[i]) > 1e-9) return false;
        return true;
    };
    // Fidget's default: looking down -z, y up, the cube [-1, 1]^3 framed at the origin
    Model d("_0 var-x\n");
    const Scene& s = d.r->scene;
    CHECK(near(s.eye, {0, 0, 10.0 / 3}));
    CHECK(near(s.target, {0, 0, 0}));
    CHECK(near(s.up, {0, 1, 0}));
    CHECK(s.fov_deg == Approx(fov));
    CHECK(s.width == 800);
    CHECK(s.height == 600);
    CHECK(s.bounds == Scene::Bounds::Sphere);
    CHECK(s.bounds_radius == Approx(std::sqrt(3.0)));
    // the image plane through the origin spans [-1, 1] vertically
    CHECK(s.eye[2] * std::tan(s.fov_deg / 2 * M_PI / 180) == Approx(1));

    // --scale frames the cube [-1/scale, 1/scale]^3; pitch, yaw and roll turn the eye and up about
    // x, y and z (right-handed)
    Model p("# Recommended render settings: --scale 0.5 --pitch 90\n_0 var-x\n");
    CHECK(near(p.r->scene.eye, {0, -20.0 / 3, 0}));
    CHECK(near(p.r->scene.up, {0, 0, 1}));
    CHECK(p.r->scene.bounds_radius == Approx(2 * std::sqrt(3.0)));
    Model y("_0 var-x\n# recommended SETTINGS:--yaw 90\n");
    CHECK(near(y.r->scene.eye, {10.0 / 3, 0, 0}));
    CHECK(near(y.r->scene.up, {0, 1, 0}));
    Model r("# Recommended settings : --roll 90\n_0 var-x\n");
    CHECK(near(r.r->scene.eye, {0, 0, 10.0 / 3}));
    CHECK(near(r.r->scene.up, {-1, 0, 0}));
    // applied in Fidget's order: pitch, then roll, then yaw
    Model all("# Recommended render settings: --pitch 90 --roll 90 --yaw 90\n_0 var-x\n");
    CHECK(near(all.r->scene.eye, {0, 0, -10.0 / 3}));
    CHECK(near(all.r->scene.up, {1, 0, 0}));
    // the comment stays a comment, and the tail says where the view came from
    std::string isf = translate("# Recommended render settings: --scale 0.7 --pitch 60 --roll 30\n_0 var-x\n");
    CHECK(lines(isf)[0] == "// Recommended render settings: --scale 0.7 --pitch 60 --roll 30");
    CHECK(lines(isf)[2] ==
          "// isf: the surface is the last clause; the view is Fidget's, with the settings of line 1 (--scale 0.7 --pitch 60 --roll 30)");
    // other comments that mention settings are only comments
    CHECK(Model("# Recommended: nothing\n# settings: --scale 2\n_0 var-x\n").r->scene.bounds_radius == Approx(std::sqrt(3.0)));

    CHECK(error_line("# Recommended settings: --scale 0.5 --zoom 3\n_0 var-x\n") ==
          "t.vm:1:37: error: unknown option '--zoom' in the settings comment (isf takes --scale, --pitch, --yaw and --roll)");
    CHECK(error_line("# Recommended settings: --scal 0.5\n_0 var-x\n") ==
          "t.vm:1:25: error: unknown option '--scal' in the settings comment; did you mean '--scale'? (isf takes --scale, "
          "--pitch, --yaw and --roll)");
    CHECK(error_line("# Recommended settings: --scale -1\n_0 var-x\n") ==
          "t.vm:1:33: error: '--scale' needs a positive number, not '-1'");
    CHECK(error_line("# Recommended settings: --pitch\n_0 var-x\n") == "t.vm:1:25: error: '--pitch' needs a number of degrees");
    CHECK(error_line("# Recommended settings: --yaw inf\n_0 var-x\n") ==
          "t.vm:1:31: error: '--yaw' needs a number of degrees, not 'inf'");
    CHECK(error_line("# Recommended settings: --roll 1 --roll 2\n_0 var-x\n") == "t.vm:1:34: error: '--roll' is given twice");
    CHECK(error_line("# Recommended settings: --roll 1\n# Recommended settings: --roll 2\n_0 var-x\n") ==
          "t.vm:2:1: error: a second settings comment (the first is on line 1)");
}

TEST_CASE("vm: long chains of clauses compile (each clause is a global let)", "[unit][vm]") {
    std::string vm = "_0 var-x\none const 1\n";
    const int n = 20000;
    char buf[64];
    for (int i = 1; i < n; i++) {
        std::snprintf(buf, sizeof buf, "_%x add _%x one\n", i, i - 1);
        vm += buf;
    }
    Model m(vm);
    CHECK(m.value(0.5) == 0.5 + (n - 1));
}

TEST_CASE("vm: is_vm_path", "[unit][vm]") {
    CHECK(is_vm_path("a.vm"));
    CHECK(is_vm_path("dir/colonnade.VM"));
    CHECK_FALSE(is_vm_path(".vm.isf"));
    CHECK_FALSE(is_vm_path("a.isf"));
    CHECK_FALSE(is_vm_path("vm"));
    CHECK_FALSE(is_vm_path(".vm"));
}

TEST_CASE("vm: the model is cut at the cube that Fidget renders", "[unit][vm]") {
    // the half-space y < 0, seen with --scale 0.5 (the cube [-2, 2]^3) and --yaw 90 (its axes turned)
    std::string isf, err;
    REQUIRE(vm_to_isf("h.vm", "# Recommended render settings: --scale 0.5 --yaw 90\n_0 var-y\n", isf, err));
    auto r = compile_ok(isf, "h.vm");
    std::vector<double> params = isf::test::default_params(r->graph);
    auto f = [&](double x, double y, double z) {
        double p[3] = {x, y, z};
        return Interpreter(r->graph).point(p, params.data()).value;
    };
    CHECK(f(0, -1, 0) == Approx(-1));       // inside the cube: the intersection, max(model, cube)
    CHECK(f(1.5, -1, -1.5) == Approx(-0.5)); // nearer a face than the model's boundary
    CHECK(f(2.5, -1, 0) == Approx(0.5)); // beyond a face: cut (the distance to the face)
    CHECK(f(0, -1, -3) == Approx(1));
    CHECK(f(0, -3, 0) == Approx(1));    // below the cube
    CHECK(f(0, 1, 0) == Approx(1));     // outside the model: the model
    // without the cut, the clauses' value everywhere
    REQUIRE(vm_to_isf("h.vm", "_0 var-y\n", isf, err, false));
    auto u = compile_ok(isf, "h.vm");
    double p[3] = {0, -3, 0};
    CHECK(Interpreter(u->graph).point(p, params.data()).value == -3);
}
