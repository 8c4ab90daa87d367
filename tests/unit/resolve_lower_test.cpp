// Name resolution and lowering: scoping, shadowing, redefinitions, recursion, arity, types,
// broadcasting, params, settings and the scene, the surface.
#include <catch2/catch.hpp>

#include "support.hpp"

#include <cmath>
#include <string>
#include <vector>

using namespace isf;
using isf::test::compile_ok;

namespace {

// The errors of src (a file called t.isf) as "LINE:COL: MESSAGE", in order; notes are left out.
std::vector<std::string> errors(const std::string& src) {
    auto r = compile_source("t.isf", src);
    std::vector<std::string> out;
    for (const Diagnostic& d : r->diags.all()) {
        if (d.severity != Severity::Error) continue;
        LineCol lc = r->sources.line_col(d.span.file, d.span.begin);
        out.push_back(std::to_string(lc.line) + ":" + std::to_string(lc.col) + ": " + d.message);
    }
    if (r->ok) CHECK(out.empty());
    CHECK(out.size() == r->diags.error_count());
    return out;
}

// The one error of src (fails unless there is exactly one).
std::string error1(const std::string& src) {
    auto e = errors(src);
    INFO(src);
    REQUIRE(e.size() == 1);
    return e[0];
}

// The notes of the first error of src as "FILE:LINE:COL: MESSAGE".
std::vector<std::string> notes(const std::string& src) {
    auto r = compile_source("t.isf", src);
    std::vector<std::string> out;
    REQUIRE_FALSE(r->diags.all().empty());
    for (const Diagnostic& n : r->diags.all()[0].notes) {
        LineCol lc = r->sources.line_col(n.span.file, n.span.begin);
        out.push_back(r->sources.name(n.span.file) + ":" + std::to_string(lc.line) + ":" + std::to_string(lc.col) + ": " +
                      n.message);
    }
    return out;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// f and its gradient at (x, y, z), by the reference interpreter, with the default params (or given ones).
PointGrad eval(const FrontendResult& r, double x, double y, double z, std::vector<double> params = {}) {
    if (params.empty()) params = isf::test::default_params(r.graph);
    double p[3] = {x, y, z};
    return Interpreter(r.graph).point(p, params.data());
}

double value(const std::string& src, double x, double y, double z) {
    auto r = compile_ok(src);
    return eval(*r, x, y, z).value;
}

size_t count_op(const Graph& g, Op op) {
    size_t n = 0;
    for (const Node& node : g.nodes) n += node.op == op;
    return n;
}

bool has_const(const Graph& g, double v) {
    for (const Node& node : g.nodes)
        if (node.op == Op::Const && node.value == v) return true;
    return false;
}

} // namespace

// ------------------------------------------------------------------------------------------------
// Names

TEST_CASE("resolve: unknown names, with a suggestion when one is close", "[unit][resolve]") {
    CHECK(error1("let radius = 1;\nsurface = length(p) - radus;") == "2:23: unknown name 'radus'; did you mean 'radius'?");
    CHECK(error1("surface = length(q) - 1;") == "1:18: unknown name 'q'; did you mean 'p'?");
    CHECK(error1("surface = length(p) - zebra;") == "1:23: unknown name 'zebra'");
    // a local is a candidate too
    CHECK(error1("fn f(width) = widthh * 2;\nsurface = f(x);") == "1:15: unknown name 'widthh'; did you mean 'width'?");
    // unknown functions look among the user's, the prelude's and the built-in ones
    CHECK(error1("surface = lenght(p) - 1;") == "1:11: unknown function 'lenght'; did you mean 'length'?");
    CHECK(error1("surface = sphre(p, 1);") == "1:11: unknown function 'sphre'; did you mean 'sphere'?");
    CHECK(error1("fn blob(q) = length(q) - 1;\nsurface = blub(p);") == "2:11: unknown function 'blub'; did you mean 'blob'?");
    CHECK(error1("surface = frobnicate(p);") == "1:11: unknown function 'frobnicate'");
    // functions and values are different namespaces
    CHECK(error1("surface = sqrt;") == "1:11: 'sqrt' is a function: call it with its arguments, e.g. sqrt(...)");
    CHECK(error1("let a = 1;\nsurface = a(x);") == "2:11: 'a' is a value, not a function");
    // several unknown names are all reported
    CHECK(errors("surface = aa + bb + cc;").size() == 3);
}

TEST_CASE("resolve: a name declared later gets a note", "[unit][resolve]") {
    const char* src = "let alpha = beta * 2;\nlet beta = 1;\nsurface = x - alpha;";
    CHECK(error1(src) == "1:13: unknown name 'beta'");
    CHECK(notes(src) == std::vector<std::string>{"t.isf:2:5: 'beta' is declared later, here; declare it before its use"});
    // a function body sees only the globals declared before it
    const char* src2 = "fn f(q) = q - kappa;\nlet kappa = 2;\nsurface = f(x);";
    CHECK(error1(src2) == "1:15: unknown name 'kappa'");
    CHECK(notes(src2).size() == 1);
    // a param counts as well
    CHECK(notes("let a = rho;\nparam rho = 1;\nsurface = x;") ==
          std::vector<std::string>{"t.isf:2:7: 'rho' is declared later, here; declare it before its use"});
    // but functions are visible everywhere in their file
    CHECK(value("surface = g(x);\nfn g(a) = a * 3;", 2, 0, 0) == 6);
}

TEST_CASE("resolve: the user's file may shadow the prelude", "[unit][resolve]") {
    // a prelude function
    CHECK(value("fn sphere(q: vec3, r) = length(q) - 2 * r;\nsurface = sphere(p, 1);", 3, 0, 0) == 1);
    CHECK(value("surface = sphere(p, 1);", 3, 0, 0) == 2);
    // a prelude let
    CHECK(value("let pi = 3;\nsurface = x - pi;", 0, 0, 0) == -3);
    CHECK(value("surface = x - pi;", 0, 0, 0) == Approx(-3.141592653589793));
    // the prelude's own functions keep calling the prelude's versions: round_box uses box
    CHECK(value("fn box(q: vec3, b) = 100;\nsurface = round_box(p, [1, 1, 1], 0.5);", 2, 0, 0) == Approx(1));
    CHECK(value("fn box(q: vec3, b) = 100;\nsurface = box(p, 1);", 2, 0, 0) == 100);
    // but built-ins cannot be redefined
    CHECK(error1("fn sqrt(a) = a;\nsurface = x;") == "1:4: 'sqrt' is a built-in function and cannot be redefined");
}

TEST_CASE("resolve: redefinition within one file is an error", "[unit][resolve]") {
    const char* src = "let a = 1;\nlet a = 2;\nsurface = x;";
    CHECK(error1(src) == "2:5: redefinition of 'a'");
    CHECK(notes(src) == std::vector<std::string>{"t.isf:1:5: first defined here"});
    CHECK(error1("param a = 1;\nlet a = 2;\nsurface = x;") == "2:5: redefinition of 'a'");
    CHECK(error1("let a = 1;\nparam a = 2;\nsurface = x;") == "2:7: redefinition of 'a'");
    const char* fsrc = "fn f(a) = a;\nfn f(b) = b * 2;\nsurface = f(x);";
    CHECK(error1(fsrc) == "2:4: redefinition of function 'f'");
    CHECK(notes(fsrc) == std::vector<std::string>{"t.isf:1:4: first defined here"});
    CHECK(error1("fn f(a, a) = a;\nsurface = f(x, x);") == "1:9: duplicate parameter 'a'");
    CHECK(error1("surface = { let t = 1; let t = 2; t } + x;") == "1:28: redefinition of 't' in the same block");
    // a let and a function of the same name live in different namespaces
    CHECK(value("let f = 2;\nfn f(a) = a * f;\nsurface = f(x);", 3, 0, 0) == 6);
    // inner blocks may shadow outer lets
    CHECK(value("surface = { let t = 1; { let t = 2; t } + t } + x;", 0, 0, 0) == 3);
}

TEST_CASE("resolve: the point p, x, y, z", "[unit][resolve]") {
    CHECK(error1("let x = 1;\nsurface = x;") == "1:5: 'x' is the point being evaluated and cannot be redefined");
    CHECK(error1("param p = 1;\nsurface = x;") == "1:7: 'p' is the point being evaluated and cannot be redefined");
    CHECK(error1("let z = 1;\nsurface = x;").find("'z' is the point") != std::string::npos);
    // function parameters may shadow them
    CHECK(value("fn f(x, p) = x + p.y;\nsurface = f(z, [1, 2, 3]);", 0, 0, 5) == 7);
    CHECK(value("fn g(y) = y * 10;\nsurface = g(x);", 2, 3, 4) == 20);
    CHECK(value("surface = p.x + 10 * y + 100 * z;", 1, 2, 3) == 321);
}

TEST_CASE("resolve: recursion is rejected", "[unit][resolve]") {
    const char* direct = "fn f(a) = f(a) + 1;\nsurface = f(x);";
    CHECK(error1(direct) == "1:11: recursive function 'f' calls itself; recursion is not supported (functions are inlined)");
    CHECK(notes(direct) == std::vector<std::string>{"t.isf:1:4: 'f' is defined here"});
    CHECK(error1("fn f(a) = g(a);\nfn g(a) = f(a);\nsurface = f(x);") ==
          "2:11: recursion between functions: f -> g -> f; recursion is not supported (functions are inlined)");
    CHECK(error1("fn f(a) = g(a);\nfn g(a) = h(a);\nfn h(a) = f(a) * 2;\nsurface = x;") ==
          "3:11: recursion between functions: f -> g -> h -> f; recursion is not supported (functions are inlined)");
    // a user function shadowing a prelude one, calling "itself", is recursive
    CHECK(contains(error1("fn sphere(q: vec3, r) = sphere(q, r);\nsurface = sphere(p, 1);"), "recursive function 'sphere'"));
    // calling a function twice, or a diamond of calls, is not recursion
    CHECK(value("fn a(t) = t + 1;\nfn b(t) = a(t) * 2;\nfn c(t) = a(t) + b(t);\nsurface = c(x) + a(x);", 1, 0, 0) == 8);
}

TEST_CASE("resolve: arity", "[unit][resolve]") {
    CHECK(error1("surface = sqrt(x, y);") == "1:11: 'sqrt' takes 1 argument, but 2 were given (sqrt(x))");
    CHECK(error1("surface = min(x);") == "1:11: 'min' takes 2 arguments, but 1 was given (min(a, b))");
    CHECK(error1("surface = clamp(x, 0);") == "1:11: 'clamp' takes 3 arguments, but 2 were given (clamp(x, lo, hi))");
    CHECK(error1("surface = length(vec3());") ==
          "1:18: 'vec3' takes 1 to 3 arguments, but 0 were given (vec3(s) or vec3(x, y, z))");
    CHECK(error1("surface = length(vec3(x, y));") ==
          "1:18: 'vec3' takes one argument (broadcast) or three (x, y, z), not two");
    const char* user = "fn f(a, b) = a + b;\nsurface = f(x);";
    CHECK(error1(user) == "2:11: 'f' takes 2 arguments, but 1 was given");
    CHECK(notes(user) == std::vector<std::string>{"t.isf:1:4: 'f' is defined here"});
    CHECK(error1("fn g() = 1;\nsurface = x - g(x);") == "2:15: 'g' takes 0 arguments, but 1 was given");
    CHECK(error1("fn h(a) = a;\nsurface = h(x, y, z);") == "2:11: 'h' takes 1 argument, but 3 were given");
    // prelude functions point at the prelude
    CHECK(error1("surface = sphere(p);") == "1:11: 'sphere' takes 2 arguments, but 1 was given");
    auto n = notes("surface = sphere(p);");
    REQUIRE(n.size() == 1);
    CHECK(n[0].rfind("<prelude>:", 0) == 0);
}

// ------------------------------------------------------------------------------------------------
// Types

TEST_CASE("lower: type errors", "[unit][lower]") {
    // a vec3 where a number is needed
    CHECK(error1("fn f(a: scalar) = a;\nsurface = f(p);") == "2:13: argument 'a' of 'f' must be a scalar, not a vec3");
    CHECK(error1("surface = [p, 1, 2].x;") == "1:12: a vector literal's components are numbers; this one is a vec3");
    CHECK(error1("param r = [1, 2, 3];\nsurface = x;") == "1:11: a param is a number; this default value is a vec3");
    // a number where a vec3 is needed
    CHECK(error1("surface = length(x);") == "1:18: the first argument of 'length' must be a vec3, not a scalar");
    CHECK(error1("surface = dot(p, 1);") == "1:18: the second argument of 'dot' must be a vec3, not a scalar");
    CHECK(error1("fn f(a: vec3) = length(a);\nsurface = f(x);") == "2:13: argument 'a' of 'f' must be a vec3, not a scalar");
    CHECK(error1("surface = x.x;") == "1:11: '.x' takes a component of a vec3, but this is a scalar");
    // if
    CHECK(error1("surface = if x < 0 then 1 else p;") == "1:11: the branches of 'if' have different types: scalar and vec3");
    CHECK(error1("surface = if x then 1 else 2;") == "1:14: the condition of 'if' must be a comparison, not a scalar");
    CHECK(error1("surface = if x < 0 then x < 1 else x < 2;") ==
          "1:11: the branches of 'if' must be numbers or vec3 (a condition cannot be selected)");
    // the surface
    CHECK(error1("surface = p;") ==
          "1:11: the surface must be a scalar expression (its zero set is drawn), not a vec3; did you mean length(...)?");
    CHECK(error1("surface = x < 0;") == "1:11: the surface must be a scalar expression (its zero set is drawn), not a bool");
    // conditions
    CHECK(error1("surface = if not 1 then x else y;") == "1:14: 'not' needs a condition (a comparison), not a scalar");
    CHECK(error1("surface = if p < 0 then x else y;") ==
          "1:14: '<' compares numbers, not vec3 and scalar (compare components, e.g. p.x < 0)");
    CHECK(error1("surface = if p == p then x else y;") ==
          "1:14: '==' compares numbers, not vec3 and vec3 (compare components, e.g. p.x < 0)");
    CHECK(error1("surface = if x < 0 and 1 then x else y;") ==
          "1:14: 'and' needs conditions (comparisons) on both sides, not bool and scalar");
    CHECK(error1("surface = x + (y < 0);") == "1:11: '+' needs numbers or vec3, not a condition (bool)");
    CHECK(error1("surface = -(x < 0);") == "1:11: '-' needs a number or a vec3, not a condition (bool)");
    CHECK(error1("surface = sqrt(x < 0);") == "1:16: the first argument of 'sqrt' is a condition (bool); it needs a number or a vec3");
    CHECK(error1("fn f(a) = a < 0;\nsurface = if f(x) then 1 else 2;") ==
          "1:11: function 'f' returns a condition (bool); functions return numbers or vec3");
    CHECK(error1("fn f(a) = a;\nsurface = f(x < 0);") ==
          "2:13: argument 'a' of 'f' is a condition (bool); functions take numbers and vec3");
    CHECK(error1("surface = p.w;") == "1:13: unknown component 'w': a vec3 has x, y and z");
}

TEST_CASE("lower: a type error inside an inlined function is reported once, with the call", "[unit][lower]") {
    const char* src = "fn f(a) = length(a);\nsurface = f(x) + f(y);";
    auto r = compile_source("t.isf", src);
    REQUIRE(r->diags.error_count() == 1);
    const Diagnostic& d = r->diags.all()[0];
    CHECK(d.message == "the first argument of 'length' must be a vec3, not a scalar");
    REQUIRE(d.notes.size() == 1);
    CHECK(d.notes[0].message == "in this call of 'f'");

    // an annotation mismatch in a function inlined twice: one error, one note for the parameter
    const char* src2 = "fn f(a: vec3) = length(a);\nfn g(b) = f(b);\nsurface = g(x) + g(y);";
    auto r2 = compile_source("t.isf", src2);
    REQUIRE(r2->diags.error_count() == 1);
    std::vector<std::string> ns;
    for (const Diagnostic& n : r2->diags.all()[0].notes) ns.push_back(n.message);
    CHECK(ns == std::vector<std::string>{"in this call of 'g'", "the parameter is declared here"});
    CHECK(r2->diags.all().size() == 1);
}

TEST_CASE("lower: generic functions are checked per call", "[unit][lower]") {
    // the same function on a scalar and on a vec3
    CHECK(value("fn twice(a) = a * 2;\nsurface = twice(x) + twice(p).y;", 1, 2, 0) == 6);
    CHECK(value("fn twice(a: scalar) = a * 2;\nsurface = twice(x);", 4, 0, 0) == 8);
}

TEST_CASE("lower: broadcasting a scalar against a vec3", "[unit][lower]") {
    auto a = compile_ok("surface = length(p + 1) - 1;");
    auto b = compile_ok("surface = length(p + [1, 1, 1]) - 1;");
    for (double t : {-2.0, 0.0, 0.5, 3.0}) {
        CHECK(eval(*a, t, 2 * t, -t).value == eval(*b, t, 2 * t, -t).value);
        CHECK(eval(*a, t, 2 * t, -t).value == Approx(std::sqrt((t + 1) * (t + 1) + (2 * t + 1) * (2 * t + 1) + (1 - t) * (1 - t)) - 1));
    }
    CHECK(value("surface = (2 * p).y;", 1, 3, 5) == 6);
    CHECK(value("surface = (p * 2).z;", 1, 3, 5) == 10);
    CHECK(value("surface = (1 - p).x;", 4, 0, 0) == -3);
    CHECK(value("surface = (p / 2).x;", 4, 0, 0) == 2);
    CHECK(value("surface = (p ^ 2).y;", 0, 3, 0) == 9);
    CHECK(value("surface = min(p, 0).x + max(p, 0).y;", -2, 5, 0) == 3);
    CHECK(value("surface = clamp(p, 0, 1).z + mix(0, p, 0.5).y;", 0, 4, 7) == 3);
    CHECK(value("surface = abs(-p).x + vec3(x).z;", 3, 0, 0) == 6);
    CHECK(value("surface = length(p - [1, 2, 3]);", 1, 2, 3) == 0);
    CHECK(value("surface = (if x < 0 then p else -p).y;", 1, 2, 3) == -2);
}

// ------------------------------------------------------------------------------------------------
// Params

TEST_CASE("lower: params are Param nodes, never folded", "[unit][lower]") {
    auto r = compile_ok("param r = 1.5;\nparam k = 2;\nsurface = length(p) - r * 2 - k * k;");
    const Graph& g = r->graph;
    REQUIRE(g.params.size() == 2);
    CHECK(g.params[0].name == "r");
    CHECK(g.params[0].value == 1.5);
    CHECK(g.params[1].name == "k");
    CHECK(g.params[1].value == 2);
    CHECK(count_op(g, Op::Param) == 2);
    for (const Node& n : g.nodes)
        if (n.op == Op::Param) CHECK((n.iarg == 0 || n.iarg == 1));
    // r * 2 is not folded to 3, k * k not to 4
    CHECK_FALSE(has_const(g, 3));
    CHECK_FALSE(has_const(g, 4));
    std::string text = print_graph(g);
    CHECK(contains(text, "= param r #0"));
    CHECK(contains(text, "= param k #1"));
    // the default values, and others
    CHECK(eval(*r, 2, 0, 0).value == Approx(2 - 3 - 4));
    CHECK(eval(*r, 2, 0, 0, {0.5, 1, 0}).value == Approx(2 - 1 - 1));

    // a let computed from a param stays a function of the param
    auto s = compile_ok("param r = 2;\nlet d = r * 3;\nsurface = x - d;");
    CHECK(count_op(s->graph, Op::Param) == 1);
    CHECK_FALSE(has_const(s->graph, 6));
    CHECK(eval(*s, 0, 0, 0, {1, 0}).value == Approx(-3));
    // a param that is not used is still a kernel argument
    auto t = compile_ok("param unused = 7;\nsurface = x;");
    REQUIRE(t->graph.params.size() == 1);
    CHECK(t->graph.params[0].value == 7);
    // defaults are constant expressions
    auto u = compile_ok("let half = 0.25;\nparam r = half * 2 + pi - pi;\nsurface = x - r;");
    CHECK(u->graph.params[0].value == Approx(0.5));
}

TEST_CASE("lower: param defaults must be constant numbers", "[unit][lower]") {
    CHECK(error1("param r = x;\nsurface = x;") == "1:11: the default value of param 'r' must be a constant (it depends on the point p)");
    CHECK(error1("param a = 1;\nparam b = a * 2;\nsurface = x;") ==
          "2:11: the default value of param 'b' must be a constant (it depends on param 'a')");
    CHECK(error1("param r = 1e308 * 10;\nsurface = x;") == "1:11: the default value of param 'r' is not finite");
}

// ------------------------------------------------------------------------------------------------
// Settings and the scene

TEST_CASE("lower: settings reach the scene", "[unit][lower]") {
    auto r = compile_ok("let d = 5;\n"
                        "camera { eye = [1, 2, -d]; target = [0, 0.5, 0]; up = [0, 0, 1]; fov = 55; }\n"
                        "light { direction = [1, 2, 3]; color = [0.5, 0.6, 0.7]; ambient = 0.25; specular = 0.4;\n"
                        "        shininess = 8; albedo = [0.1, 0.2, 0.3]; }\n"
                        "image { width = 320; height = 200; background = [0.1, 0.1, 0.2]; }\n"
                        "bounds sphere { center = [1, 0, 0]; radius = 2.5; }\n"
                        "surface = length(p) - 1;");
    const Scene& s = r->scene;
    CHECK(s.eye == Vec3d{1, 2, -5});
    CHECK(s.target == Vec3d{0, 0.5, 0});
    CHECK(s.up == Vec3d{0, 0, 1});
    CHECK(s.fov_deg == 55);
    CHECK(s.light_dir == Vec3d{1, 2, 3});
    CHECK(s.light_color == Vec3d{0.5, 0.6, 0.7});
    CHECK(s.ambient == 0.25);
    CHECK(s.specular == 0.4);
    CHECK(s.shininess == 8);
    CHECK(s.albedo == Vec3d{0.1, 0.2, 0.3});
    CHECK(s.width == 320);
    CHECK(s.height == 200);
    CHECK(s.background == Vec3d{0.1, 0.1, 0.2});
    CHECK(s.bounds == Scene::Bounds::Sphere);
    CHECK(s.bounds_center == Vec3d{1, 0, 0});
    CHECK(s.bounds_radius == 2.5);

    auto b = compile_ok("bounds box { min = [-1, -2, -3]; max = [1, 2, 3]; }\nlight { colour = [1, 0, 0]; }\nsurface = x;");
    CHECK(b->scene.bounds == Scene::Bounds::Box);
    CHECK(b->scene.bounds_min == Vec3d{-1, -2, -3});
    CHECK(b->scene.bounds_max == Vec3d{1, 2, 3});
    CHECK(b->scene.light_color == Vec3d{1, 0, 0});

    // without settings: the defaults
    auto d = compile_ok("surface = x;");
    Scene def;
    CHECK(d->scene.eye == def.eye);
    CHECK(d->scene.fov_deg == def.fov_deg);
    CHECK(d->scene.width == def.width);
    CHECK(d->scene.height == def.height);
    CHECK(d->scene.bounds == Scene::Bounds::None);
    // a block sets only what it names
    auto e = compile_ok("camera { fov = 30; }\nsurface = x;");
    CHECK(e->scene.fov_deg == 30);
    CHECK(e->scene.eye == def.eye);
    CHECK(e->scene.target == def.target);
}

TEST_CASE("lower: settings errors", "[unit][lower]") {
    const std::string fov_msg = "'fov' is the vertical field of view in degrees: it must lie between 0 and 180";
    CHECK(error1("camera { fov = 200; }\nsurface = x;") == "1:16: " + fov_msg);
    CHECK(error1("camera { fov = 0; }\nsurface = x;") == "1:16: " + fov_msg);
    CHECK(error1("camera { fov = 180; }\nsurface = x;") == "1:16: " + fov_msg);
    CHECK(error1("camera { fov = -10; }\nsurface = x;") == "1:16: " + fov_msg);
    const std::string px = "' must be a whole number of pixels from 1 to 16384";
    CHECK(error1("image { width = 0; }\nsurface = x;") == "1:17: 'width" + px);
    CHECK(error1("image { width = 1e6; }\nsurface = x;") == "1:17: 'width" + px);
    CHECK(error1("image { height = 100.5; }\nsurface = x;") == "1:18: 'height" + px);
    CHECK(error1("image { width = 16385; }\nsurface = x;") == "1:17: 'width" + px);
    CHECK(compile_ok("image { width = 1; height = 16384; }\nsurface = x;")->scene.height == 16384);
    // constants only
    CHECK(error1("camera { fov = x + 40; }\nsurface = x;") == "1:16: setting 'fov' must be a constant (it depends on the point p)");
    CHECK(error1("camera { eye = p; }\nsurface = x;") == "1:16: setting 'eye' must be a constant (it depends on the point p)");
    CHECK(error1("param r = 1;\ncamera { fov = 40 * r; }\nsurface = x;") ==
          "2:16: setting 'fov' must be a constant (it depends on param 'r')");
    CHECK(error1("image { width = 1e308 * 10; }\nsurface = x;") == "1:17: setting 'width' is not finite");
    // types
    CHECK(error1("camera { fov = [1, 2, 3]; }\nsurface = x;") == "1:16: setting 'fov' must be a scalar, not a vec3");
    CHECK(error1("camera { eye = 4; }\nsurface = x;") == "1:16: setting 'eye' must be a vec3, not a scalar");
    // keys
    CHECK(error1("camera { eyes = [0, 0, -4]; }\nsurface = x;") == "1:10: unknown setting 'eyes' in 'camera'; did you mean 'eye'?");
    CHECK(error1("image { heigth = 10; }\nsurface = x;") == "1:9: unknown setting 'heigth' in 'image'; did you mean 'height'?");
    CHECK(error1("camera { zoom = 2; }\nsurface = x;") ==
          "1:10: unknown setting 'zoom' in 'camera' (it takes eye, target, up, fov)");
    CHECK(error1("bounds box { radius = 2; min = [0, 0, 0]; max = [1, 1, 1]; }\nsurface = x;") ==
          "1:14: unknown setting 'radius' in 'bounds box' (it takes min, max)");
    // duplicates
    const char* dup = "camera { fov = 30;\n fov = 40; }\nsurface = x;";
    CHECK(error1(dup) == "2:2: setting 'fov' is given twice");
    CHECK(notes(dup) == std::vector<std::string>{"t.isf:1:10: first given here"});
    CHECK(error1("light { color = [1, 1, 1]; colour = [1, 1, 1]; }\nsurface = x;") == "1:28: setting 'colour' is given twice");
    const char* two = "camera { fov = 30; }\ncamera { fov = 40; }\nsurface = x;";
    CHECK(error1(two) == "2:1: a second 'camera' block");
    CHECK(notes(two) == std::vector<std::string>{"t.isf:1:1: the first is here"});
    CHECK(error1("bounds sphere { radius = 1; }\nbounds box { min = [0, 0, 0]; max = [1, 1, 1]; }\nsurface = x;") ==
          "2:1: a second 'bounds' block");
    // consistency
    CHECK(error1("bounds sphere { center = [0, 0, 0]; }\nsurface = x;") == "1:1: 'bounds sphere' needs a positive 'radius'");
    CHECK(errors("bounds sphere { radius = -1; }\nsurface = x;").size() == 1); // not positive, so missing
    CHECK(error1("bounds box { min = [0, 0, 0]; }\nsurface = x;") == "1:1: 'bounds box' needs both 'min' and 'max'");
    CHECK(error1("bounds box { min = [0, 2, 0]; max = [1, 1, 1]; }\nsurface = x;") ==
          "1:1: 'bounds box': 'min' must be below 'max' in every coordinate");
    CHECK(error1("camera { eye = [1, 1, 1]; target = [1, 1, 1]; }\nsurface = x;") ==
          "1:1: the camera's 'eye' and 'target' are the same point");
    CHECK(error1("light { shininess = 0; }\nsurface = x;") == "1:21: 'shininess' must be positive");
}

// ------------------------------------------------------------------------------------------------
// The surface

TEST_CASE("resolve and lower: exactly one surface", "[unit][resolve]") {
    CHECK(error1("let a = 1;") == "1:1: no 'surface' declaration: add one, e.g. 'surface = length(p) - 1;'");
    CHECK(error1("") == "1:1: no 'surface' declaration: add one, e.g. 'surface = length(p) - 1;'");
    CHECK(error1("// only a comment\n") == "1:1: no 'surface' declaration: add one, e.g. 'surface = length(p) - 1;'");
    const char* two = "surface = x;\nsurface = y;";
    CHECK(error1(two) == "2:1: a second 'surface' declaration (a file defines one surface)");
    CHECK(notes(two) == std::vector<std::string>{"t.isf:1:1: the first is here"});
    // the graph has one output, the surface
    auto r = compile_ok("let unused = x * 100;\nsurface = y;");
    REQUIRE(r->graph.outputs.size() == 1);
    CHECK(r->graph.output_names == std::vector<std::string>{"surface"});
    CHECK(eval(*r, 5, 7, 0).value == 7);
    CHECK(eval(*r, 5, 7, 0).grad[1] == 1);
    CHECK(eval(*r, 5, 7, 0).grad[0] == 0);
}

TEST_CASE("lower: inlining that grows too large is an error, not a hang", "[unit][lower]") {
    std::string src = "fn f0(a) = a * a + 1;\n";
    for (int i = 1; i <= 30; i++)
        src += "fn f" + std::to_string(i) + "(a) = f" + std::to_string(i - 1) + "(a) + f" + std::to_string(i - 1) + "(a + 1);\n";
    src += "surface = f30(x);\n";
    auto e = errors(src);
    REQUIRE(e.size() == 1);
    CHECK(contains(e[0], "the expression graph is too large"));
}

TEST_CASE("resolve: a swap of two letters is one edit away", "[unit][resolve]") {
    CHECK(closest_name("fvo", {"fov", "eye", "up"}) == "fov");
    CHECK(closest_name("widht", {"width", "height"}) == "width");
    CHECK(contains(error1("camera { fvo = 40; }\nsurface = x;"), "did you mean 'fov'?"));
}

TEST_CASE("lower: an up parallel to the view direction is a warning, not an error", "[unit][lower]") {
    auto r = compile_source("t.isf", "camera { eye = [0, 5, 0]; target = [0, 0, 0]; up = [0, 1, 0]; }\nsurface = x;");
    REQUIRE(r->ok);
    bool warned = false;
    for (const Diagnostic& d : r->diags.all())
        warned |= d.severity == Severity::Warning && contains(d.message, "parallel to its view direction");
    CHECK(warned);
}

TEST_CASE("lex: a UTF-8 byte-order mark at the start is skipped", "[unit][lexer]") {
    auto r = compile_source("t.isf", "\xEF\xBB\xBFsurface = length(p) - 1;");
    CHECK(r->ok);
    CHECK_FALSE(compile_source("t.isf", "surface = \xEF\xBB\xBF length(p) - 1;")->ok);
}

TEST_CASE("fold: pow with constant operands follows the binary-powering rule", "[unit][lower]") {
    // x^3 at x = c and c^3 folded must agree: both are binary powering, not C pow
    double c = 1.0010030090270812;
    auto folded = compile_ok("param q = 1.0010030090270812 ^ 3; surface = x ^ 3 - 1.0010030090270812 ^ 3 + q * 0;");
    CHECK(eval(*folded, c, 0, 0).value == 0.0);
    CHECK(folded->graph.params[0].value == c * c * c);
}
