// The isfc command line: commands, options, exit statuses (0 success, 1 errors in the input, 2 a
// wrong command line) and what goes to stdout and stderr.  Every call runs under `timeout 60`.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

TEST_CASE("isfc --help and --version", "[cli]") {
    for (const char* flag : {"--help", "-h"}) {
        Run r = isfc({flag});
        CHECK(r.status == 0);
        CHECK(r.err.empty());
        CHECK(r.out.rfind("usage: isfc", 0) == 0);
        for (const char* cmd : {"check", "emit-ir", "emit-llvm", "eval", "--timings", "--after-each", "--param", "-O"})
            CHECK(has(r.out, cmd));
        CHECK(has(r.out, "exit status"));
    }
    Run v = isfc({"--version"});
    CHECK(v.status == 0);
    CHECK(v.err.empty());
    CHECK(v.out.rfind("isfc ", 0) == 0);
    CHECK(v.out.find_first_of("0123456789") == 5);
    CHECK(count_lines_starting(v.out, "isfc ") == 1);
}

TEST_CASE("isfc: wrong command lines exit with 2", "[cli]") {
    check_usage_error(isfc({}), "no command given");
    check_usage_error(isfc({"frobnicate", kSphere}), "unknown command 'frobnicate'");
    check_usage_error(isfc({"check", kSphere, "--frobnicate"}), "unknown option '--frobnicate' for 'check'");
    check_usage_error(isfc({"check", "-x", kSphere}), "unknown option '-x'");
    check_usage_error(isfc({"check"}), "'check' needs a FILE.isf");
    check_usage_error(isfc({"emit-ir"}), "'emit-ir' needs a FILE.isf");
    check_usage_error(isfc({"emit-llvm"}), "'emit-llvm' needs a FILE.isf");
    check_usage_error(isfc({"check", kSphere, kSphere}), "'check' takes one FILE");
    check_usage_error(isfc({"emit-llvm", kSphere, "-O", "7"}), "'-O' takes a level from 0 to 3, not '7'");
    check_usage_error(isfc({"emit-llvm", kSphere, "-O"}), "option '-O' needs a level from 0 to 3");
    check_usage_error(isfc({"eval", kSphere, "2", "0"}), "'eval' takes FILE X Y Z");
    check_usage_error(isfc({"eval", kSphere, "2", "abc", "0"}), "'abc' is not a finite number");
    check_usage_error(isfc({"eval", kSphere, "2", "0", "1e999"}), "'1e999' is not a finite number");
    check_usage_error(isfc({"eval", kSphere, "2", "0", "0", "--radius", "-1"}), "'--radius' needs a non-negative number");
    check_usage_error(isfc({"eval", kSphere, "2", "0", "0", "--param", "r"}), "'--param' takes NAME=VALUE");
    check_usage_error(isfc({"eval", kSphere, "2", "0", "0", "--param", "r=big"}), "'--param' takes NAME=VALUE");
    // an option of another command
    check_usage_error(isfc({"check", kSphere, "--radius", "1"}), "'check' does not take the option '--radius'");
    check_usage_error(isfc({"emit-ir", kSphere, "--timings"}), "'emit-ir' does not take the option '--timings'");
}

TEST_CASE("isfc: files that cannot be read exit with 1", "[cli]") {
    std::string missing = scratch() + "/does-not-exist.isf";
    Run r = isfc({"check", missing});
    CHECK(r.status == 1);
    CHECK(r.out.empty());
    CHECK(r.err == "isfc: error: cannot read '" + missing + "': No such file or directory\n");
}

TEST_CASE("isfc: a directory as the file is a clean error", "[cli]") {
    Run r = isfc({"check", scratch()});
    INFO("stderr: " << r.err);
    CHECK(r.status == 1);
    CHECK(r.out.empty());
    CHECK(r.err.rfind("isfc: error: ", 0) == 0);
    CHECK(has(r.err, scratch()));
    CHECK(has(r.err, "directory"));
    CHECK_FALSE(has(r.err, "MiB")); // not "too large for a source file (8796093022207 MiB ...)"
    CHECK(count_lines_starting(r.err, "isfc: ") == 1);
}

TEST_CASE("isfc check", "[cli]") {
    Run ok = isfc({"check", kSphere});
    CHECK(ok.status == 0);
    CHECK(ok.out.empty());
    CHECK(ok.err.empty());

    Run t = isfc({"check", "--timings", kSphere});
    CHECK(t.status == 0);
    CHECK(t.err.empty());
    CHECK(t.out.rfind(kSphere + ": ok: ", 0) == 0);
    for (const char* phase : {"  parse ", "  resolve ", "  lower ", "  passes ", "  optimise ", "  jit ", "  total "}) {
        INFO(phase);
        CHECK(count_lines_starting(t.out, phase) == 1);
    }
    CHECK(count_lines_starting(t.out, "  ") >= 7);
    CHECK(has(t.out, " ms"));

    // the kernels compile on N threads: one, or several (the wall time's line says how many)
    Run t1 = isfc({"check", "--timings", "--threads", "1", kSphere});
    CHECK(t1.status == 0);
    CHECK(count_lines_starting(t1.out, "  compile ") == 1);
    CHECK(has(t1.out, "on 1 compile thread)"));
    Run t3 = isfc({"check", "--timings", "--threads", "3", kSphere});
    CHECK(t3.status == 0);
    CHECK(has(t3.out, "on 3 compile threads)"));
    for (const char* n : {"0", "65", "-1", "two"}) {
        INFO(n);
        Run b = isfc({"check", "--threads", n, kSphere});
        CHECK(b.status == 2);
        CHECK(has(b.err, "'--threads'"));
        CHECK(b.out.empty());
    }

    std::string bad = write_file("bad.isf", "let radius = 1;\nsurface = length(p) - radus;\n");
    Run e = isfc({"check", bad});
    CHECK(e.status == 1);
    CHECK(e.out.empty());
    CHECK(e.err.rfind(bad + ":2:23: error: unknown name 'radus'; did you mean 'radius'?\n", 0) == 0);
    CHECK(has(e.err, "\nsurface = length(p) - radus;\n                      ^~~~~\n"));
    CHECK_FALSE(has(e.err, "\033[")); // stderr is not a terminal: no colour by default

    Run c = isfc({"check", "--color", bad});
    CHECK(c.status == 1);
    CHECK(has(c.err, "\033["));
    Run nc = isfc({"check", "--no-color", bad});
    CHECK_FALSE(has(nc.err, "\033["));

    std::string two = write_file("two.isf", "surface = aa + bb;\n");
    Run e2 = isfc({"check", two});
    CHECK(e2.status == 1);
    CHECK(count_lines_starting(e2.err, two + ":1:") == 2);
    CHECK(has(e2.err, "\n2 errors generated.\n"));

    std::string syntax = write_file("syntax.isf", "surface = (x;\n");
    Run e3 = isfc({"check", syntax});
    CHECK(e3.status == 1);
    CHECK(e3.err.rfind(syntax + ":1:13: error: expected ')' to close '(', found ';'\n", 0) == 0);
}

TEST_CASE("isfc emit-ir", "[cli]") {
    Run r = isfc({"emit-ir", kSphere});
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK(count_lines_starting(r.out, "output surface = %") == 1);
    CHECK(count_lines_starting(r.out, "%0 = x") == 1);
    CHECK(has(r.out, "= sqrt %"));
    CHECK_FALSE(has(r.out, "; ---- after"));

    Run a = isfc({"emit-ir", kSphere, "--after-each"});
    CHECK(a.status == 0);
    CHECK(a.err.empty());
    CHECK(a.out.rfind("; ---- after lowered: ", 0) == 0);
    for (const char* pass : {"; ---- after dce: ", "; ---- after fold: ", "; ---- after simplify: ", "; ---- after cse: ",
                             "; ---- after balance: "})
        CHECK(count_lines_starting(a.out, pass) >= 1);
    CHECK(count_lines_starting(a.out, "output surface = %") == count_lines_starting(a.out, "; ---- after "));

    std::string prm = write_file("param.isf", "param r = 2;\nsurface = length(p) - r * r;\n");
    Run pr = isfc({"emit-ir", prm});
    CHECK(pr.status == 0);
    CHECK(has(pr.out, "= param r #0\n"));
    CHECK_FALSE(has(pr.out, "const 4\n"));

    std::string bad = write_file("bad-ir.isf", "surface = p;\n");
    Run e = isfc({"emit-ir", bad});
    CHECK(e.status == 1);
    CHECK(e.out.empty());
    CHECK(e.err.rfind(bad + ":1:11: error: the surface must be a scalar", 0) == 0);
}

TEST_CASE("isfc emit-llvm", "[cli]") {
    Run r = isfc({"emit-llvm", kSphere});
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK(count_lines_starting(r.out, "define ") == 3);
    CHECK(count_lines_starting(r.out, "define void @isf_kernel_point(") == 1);
    CHECK(count_lines_starting(r.out, "define double @isf_kernel_value(") == 1);
    CHECK(count_lines_starting(r.out, "define void @isf_kernel_raa(") == 1);
    Run o0 = isfc({"emit-llvm", kSphere, "-O", "0"});
    CHECK(o0.status == 0);
    CHECK(count_lines_starting(o0.out, "define ") >= 2);
}

TEST_CASE("isfc eval", "[cli]") {
    Run r = isfc({"eval", kSphere, "2", "0", "0"});
    CHECK(r.status == 0);
    CHECK(r.err.empty());
    CHECK(count_lines_starting(r.out, "f(2, 0, 0) = 1\n") == 1);
    CHECK(has(r.out, "\ngradient = (1, 0, 0)\n"));
    CHECK(count_lines_starting(r.out, "rAA over the box of half-width 0: [") == 1);

    // negative numbers are coordinates, not options
    Run n = isfc({"eval", kSphere, "0", "-3", "0"});
    CHECK(n.status == 0);
    CHECK(has(n.out, "f(0, -3, 0) = 2\n"));
    CHECK(has(n.out, "\ngradient = (0, -1, 0)\n"));

    std::string prm = write_file("ball.isf", "param r = 1;\nsurface = length(p) - r;\n");
    Run d = isfc({"eval", prm, "2", "0", "0"});
    CHECK(d.status == 0);
    CHECK(has(d.out, "f(2, 0, 0) = 1\n"));
    Run p = isfc({"eval", prm, "2", "0", "0", "--param", "r=0.5"});
    CHECK(p.status == 0);
    CHECK(has(p.out, "f(2, 0, 0) = 1.5\n"));
    Run rad = isfc({"eval", prm, "2", "0", "0", "--radius", "0.25"});
    CHECK(rad.status == 0);
    CHECK(has(rad.out, "rAA over the box of half-width 0.25: ["));

    // subnormal numbers are finite numbers
    Run sub = isfc({"eval", kSphere, "1e-310", "0", "0"});
    CHECK(sub.status == 0);
    CHECK(has(sub.out, "f(9.9999999999999694e-311, 0, 0) = -1\n"));

    Run u = isfc({"eval", kSphere, "2", "0", "0", "--param", "r=1"});
    CHECK(u.status == 1);
    CHECK(u.out.empty());
    CHECK(u.err == "isfc: error: the surface has no param 'r'\n");

    std::string bad = write_file("bad-eval.isf", "surface = length(p) - ;\n");
    Run e = isfc({"eval", bad, "1", "2", "3"});
    CHECK(e.status == 1);
    CHECK(e.out.empty());
    CHECK(e.err.rfind(bad + ":1:23: error: expected an expression, found ';'", 0) == 0);
}
