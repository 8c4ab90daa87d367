// isfc repl: scripted sessions.  Piped input (stdin is not a terminal: no line editing, no preview
// unless asked for) checks what the REPL prints, the errors with their carets, that an error keeps
// the last good surface, and the files :save and :render write; a session saved with :save renders
// with `isfc render` to the same image as :render.  A tmux-driven run checks the interactive
// terminal: libedit's prompt and continuation prompt, Ctrl-C dropping a line, and the half-block
// preview at the top of the screen.
#include <catch2/catch.hpp>

#include "cli/cli_support.hpp"

#include "image_io.hpp"

#include <chrono>
#include <thread>

namespace {

// isfc repl ARGS in dir, with the script as its stdin.
Run repl_run(const std::string& dir, const std::string& script, const std::vector<std::string>& args = {}) {
    std::ofstream(dir + "/script.txt") << script;
    std::string cmd = "cd " + quote(dir) + " && timeout 120 env -u DISPLAY -u WAYLAND_DISPLAY " + quote(ISFC_PATH) + " repl";
    for (const std::string& a : args) cmd += " " + quote(a);
    cmd += " < script.txt > stdout.txt 2> stderr.txt";
    int w = std::system(("bash -c " + quote(cmd)).c_str());
    Run r;
    r.status = w != -1 && WIFEXITED(w) ? WEXITSTATUS(w) : -1;
    r.out = isf::test::read_text(dir + "/stdout.txt");
    r.err = isf::test::read_text(dir + "/stderr.txt");
    return r;
}

std::vector<float> pixels(const std::string& path, int& w, int& h) {
    int c;
    std::vector<float> px;
    REQUIRE(isf::read_image(path, w, h, c, px) == "");
    REQUIRE(c == 3);
    return px;
}

long lit(const std::vector<float>& px) {
    long n = 0;
    for (size_t i = 0; i + 2 < px.size(); i += 3) n += px[i] + px[i + 1] + px[i + 2] > 0;
    return n;
}

} // namespace

TEST_CASE("isfc repl: a piped session defines, redefines, reports errors and saves", "[cli][repl]") {
    std::string d = fresh_dir("repl-session");
    const std::string script =
        "let r = 1;\n"                               // 1
        ":render early.png\n"                        // 2: nothing to render yet
        "surface = sphere(p, r);\n"                  // 3
        ":size 64 48\n"                              // 4
        ":render first.png\n"                        // 5
        "surface = sphere(p, r * s\n"                // 6: a multi-line input that uses a later let
        "    + 0);\n"                                // 7
        "let s = 0.5;\n"                             // 8
        "surface = sphere(p, r * s\n"                // 9
        "    + 0);\n"                                // 10
        "surface = length(p) - ;\n"                  // 11: a syntax error
        "let r = [1, 2, 3];\n"                       // 12: breaks the surface (a vec3 radius)
        "let r = 2\n"                                // 13: no ';' ...
        "\n"                                         // 14: ... an empty line ends it
        ":render kept.png\n"                         // 15: the last good surface stays
        "param k = 0.7;\n"                           // 16
        "surface = sphere(p, k);\n"                  // 17
        ":param k 0.9\n"                             // 18
        ":param nope 1\n"                            // 19
        ":camera orbit 30 10\n"                      // 20
        ":camera fov 35\n"                           // 21
        ":camera eye 0 0 0\n"                        // 22: the eye on the target
        ":list\n"                                    // 23
        ":save saved.isf\n"                          // 24
        ":render final.png\n"                        // 25
        ":stats\n"                                   // 26
        ":bogus\n"                                   // 27
        ":quit\n"
        "surface = never(p);\n";                     // after :quit: not read
    Run r = repl_run(d, script);
    INFO("stdout:\n" << r.out << "\nstderr:\n" << r.err);
    CHECK(r.status == 0);
    // what it said
    CHECK(has(r.out, "defined r (no surface yet: type 'surface = ...;')"));
    CHECK(has(r.err, "isfc: repl: no surface yet: nothing to render"));
    CHECK(has(r.out, "defined surface; compiled in "));
    CHECK(has(r.out, "size 64x48"));
    CHECK(has(r.out, "wrote first.png (64x48, "));
    // line 6: 's' is not defined yet
    CHECK(has(r.err, "<stdin>:6:25: error: unknown name 's'; did you mean 'p'?\nsurface = sphere(p, r * s\n                        ^"));
    CHECK(has(r.out, "defined s; compiled"));
    CHECK(has(r.out, "redefined surface; compiled"));
    CHECK(has(r.err, "<stdin>:11:23: error: expected an expression, found ';'\nsurface = length(p) - ;\n                      ^\n"));
    // the vec3 r breaks the surface defined earlier: the error points into the session
    CHECK(has(r.err, "<session>:"));
    CHECK(has(r.err, "the surface must be a scalar expression"));
    CHECK(has(r.err, "<stdin>:13:10: error: expected ';' after the value of 'let'"));
    CHECK(count_lines_starting(r.err, "isfc: repl: not changed; the last good surface stays") == 4);
    CHECK(has(r.out, "wrote kept.png (64x48, "));
    CHECK(has(r.out, "param k = 0.9 (no recompilation)"));
    CHECK(has(r.err, "isfc: repl: the surface has no param 'nope'"));
    CHECK(has(r.out, "camera: eye ["));
    CHECK(has(r.err, "isfc: repl: the eye and the target must differ"));
    CHECK(has(r.out, "saved saved.isf"));
    CHECK(has(r.out, "surface: "));
    CHECK(has(r.err, "isfc: repl: unknown command ':bogus' (:help lists the commands)"));
    CHECK(!has(r.err, "never"));

    // the smaller sphere replaced the first; the errors kept it
    int w, h, w2, h2;
    std::vector<float> first = pixels(d + "/first.png", w, h), kept = pixels(d + "/kept.png", w2, h2);
    CHECK(w == 64);
    CHECK(h == 48);
    CHECK(lit(kept) > 0);
    CHECK(lit(kept) < lit(first));
    CHECK(!exists(d + "/early.png"));

    // the saved session: in dependency order, with the param's new value and the moved camera
    std::string saved = isf::test::read_text(d + "/saved.isf");
    INFO("saved:\n" << saved);
    size_t at_r = saved.find("let r = 1;\n"), at_s = saved.find("let s = 0.5;\n"), at_k = saved.find("param k = 0.9;\n"),
           at_surface = saved.find("surface = sphere(p, k);\n");
    CHECK(at_r < at_s);
    CHECK(at_s < at_k);
    CHECK(at_k < at_surface);
    CHECK(at_surface != std::string::npos);
    CHECK(has(saved, "    fov = 35;\n"));
    CHECK(has(saved, "image { width = 64; height = 48; background = [0, 0, 0]; }"));
    CHECK(has(r.out, "   5  surface = sphere(p, k);")); // (:list numbers the lines of the session)
    // renders with isfc render to the same image as :render
    Run rr = isfc_in({"render", "saved.isf", "-o", "again.png", "-q"}, d);
    CHECK(rr.status == 0);
    int w3, h3;
    std::vector<float> fin = pixels(d + "/final.png", w, h), again = pixels(d + "/again.png", w3, h3);
    CHECK(w3 == w);
    CHECK(h3 == h);
    CHECK(lit(fin) > 0);
    CHECK(fin == again);
    // nothing else was written
    CHECK(listing(d) == std::vector<std::string>{"again.png", "final.png", "first.png", "kept.png", "saved.isf", "script.txt",
                                                 "stderr.txt", "stdout.txt"});
}

TEST_CASE("isfc repl: :load, settings, the preview file and :show", "[cli][repl]") {
    std::string d = fresh_dir("repl-load");
    std::ofstream(d + "/bad.isf") << "surface = length(p) -;\n";
    std::ofstream(d + "/scene.isf") << isf::test::read_text(kSphere);
    const std::string script =
        ":load bad.isf\n"
        ":load missing.isf\n"
        ":load scene.isf\n"
        ":size 48 32\n"
        ":show depth\n"
        ":show colours\n"
        "light { albedo = [1, 0, 0]; }\n"
        ":render red.png\n"
        ":camera zoom 2\n"
        ":camera\n"
        ":save out.isf\n"
        ":save /nonexistent-dir/x.isf\n"
        ":load\n"
        ":size 0 10\n";
    Run r = repl_run(d, script, {"--preview-file", "view.png", "--refresh", "20"});
    INFO("stdout:\n" << r.out << "\nstderr:\n" << r.err);
    CHECK(r.status == 0); // (the end of the input ends it)
    CHECK(has(r.err, "bad.isf:1:22: error: expected an expression, found ';'"));
    CHECK(has(r.err, "isfc: repl: not loaded; the session is unchanged"));
    CHECK(has(r.err, "isfc: error: cannot read 'missing.isf'"));
    CHECK(has(r.out, "loaded scene.isf (2 definitions)"));
    CHECK(has(r.out, "showing depth"));
    CHECK(has(r.err, "isfc: repl: usage: :show shade|depth|normal|variance"));
    CHECK(has(r.out, "defined light"));
    CHECK(has(r.out, "eye = [0, 0, -2];"));
    CHECK(has(r.err, "/nonexistent-dir"));
    CHECK(has(r.err, "isfc: repl: usage: :load FILE.isf"));
    CHECK(has(r.err, "isfc: repl: usage: :size W H"));
    CHECK(!exists(d + "/nonexistent-dir"));
    // the preview file holds the depth buffer (grey), the render the red sphere
    int w, h;
    std::vector<float> view = pixels(d + "/view.png", w, h), red = pixels(d + "/red.png", w, h);
    CHECK(w == 48);
    CHECK(h == 32);
    bool grey = true, lit_view = false;
    for (size_t i = 0; i < view.size(); i += 3) {
        grey = grey && view[i] == view[i + 1] && view[i] == view[i + 2];
        lit_view = lit_view || view[i] > 0;
    }
    CHECK(grey);
    CHECK(lit_view);
    bool only_red = true;
    for (size_t i = 0; i < red.size(); i += 3) only_red = only_red && red[i + 1] == 0 && red[i + 2] == 0;
    CHECK(only_red);
    CHECK(lit(red) > 0);
    std::string saved = isf::test::read_text(d + "/out.isf");
    CHECK(has(saved, "light { albedo = [1, 0, 0]; }"));
    CHECK(has(saved, "image { width = 48; height = 32;"));
}

TEST_CASE("isfc repl: an unfinished input does not swallow the next command", "[cli][repl]") {
    std::string d = fresh_dir("repl-unfinished");
    const std::string script =
        "surface = sphere(p, 1);\n"   // 1
        ":size 32 24\n"               // 2
        "let broken = (1 +\n"         // 3: unfinished (an open bracket) ...
        ":save one.isf\n"             // 4: ... a command: the input is dropped, the save happens
        "@@@ broken ???\n"            // 5: lexical errors: no line can finish it, so it ends at once
        ":render one.png\n"           // 6: a command, not more of line 5
        "let k = 2 *\n"               // 7: unfinished again ...
        "  3;\n"                      // 8: ... and finished: a two-line input still works
        "fn f(q\n"                    // 9: a ':' before a type continues the input
        "  :scalar) = q + k;\n"       // 10
        "let z = f(\n"                // 11
        ":quit\n"                     // 12: quits; the unfinished line 11 is dropped
        "surface = never(p);\n";      // not read
    Run r = repl_run(d, script);
    INFO("stdout:\n" << r.out << "\nstderr:\n" << r.err);
    CHECK(r.status == 0);
    CHECK(has(r.out, "(the unfinished input from line 3 is dropped: it never reached the session)"));
    CHECK(has(r.out, "saved one.isf"));
    CHECK(has(r.err, "<stdin>:5:1: error: unexpected character '@'"));
    CHECK(!has(r.err, "one.isf")); // the command was never lexed as isf
    CHECK(!has(r.err, "one.png"));
    CHECK(has(r.out, "wrote one.png (32x24, "));
    CHECK(has(r.out, "defined k; compiled"));
    CHECK(has(r.out, "defined fn f; compiled"));
    CHECK(has(r.out, "(the unfinished input from line 11 is dropped: it never reached the session)"));
    CHECK(!has(r.err, "never"));
    CHECK(isf::test::read_text(d + "/one.isf").find("broken") == std::string::npos);
    int w, h;
    std::vector<float> px = pixels(d + "/one.png", w, h);
    CHECK(w == 32);
    CHECK(lit(px) > 0);
}

TEST_CASE("isfc repl: wrong command lines", "[cli][repl]") {
    check_usage_error(isfc({"repl", "a.isf", "b.isf"}), "'repl' takes at most one FILE.isf");
    check_usage_error(isfc({"repl", "--no-preview", "--terminal"}), "contradict each other");
    check_usage_error(isfc({"repl", "--refresh", "5"}), "'--refresh' needs a number from 10");
    check_usage_error(isfc({"repl", "--samples", "2"}), "'repl' does not take the option '--samples'");
    Run r = isfc({"repl", "--preview-file", "/nonexistent-dir/v.png"});
    CHECK(r.status == 1);
    CHECK(has(r.err, "/nonexistent-dir"));
    // a file with errors: printed, and the session starts empty
    std::string d = fresh_dir("repl-args");
    std::ofstream(d + "/bad.isf") << "surface = q;\n";
    Run s = repl_run(d, ":list\n", {"bad.isf"});
    CHECK(s.status == 0);
    CHECK(has(s.err, "bad.isf:1:11: error: unknown name 'q'"));
    CHECK(has(s.out, "(the session is empty)"));
}

TEST_CASE("isfc repl: an interactive session in a terminal (tmux)", "[cli][repl][tmux]") {
    if (std::system("command -v tmux > /dev/null") != 0) FAIL("tmux is not installed: run scripts/setup.sh");
    std::string d = fresh_dir("repl-tmux");
    std::string sock = "isf-test-" + std::to_string(getpid());
    std::string tmux = "tmux -L " + sock + " -f /dev/null";
    struct Kill {
        std::string tmux;
        ~Kill() { std::system((tmux + " kill-server > /dev/null 2>&1").c_str()); }
    } kill{tmux};
    std::string cmd = "cd " + quote(d) + " && env -u DISPLAY -u WAYLAND_DISPLAY HOME=" + quote(d) + " " + quote(ISFC_PATH) +
                      " repl --terminal --refresh 20; s=$?; stty -a > stty_after; echo EXIT=$s > status";
    REQUIRE(std::system((tmux + " new-session -d -x 100 -y 40 " + quote(cmd)).c_str()) == 0);
    auto screen = [&](bool colour = false) {
        std::string f = d + "/screen";
        std::system((tmux + " capture-pane -p " + (colour ? "-e " : "") + "> " + quote(f)).c_str());
        return isf::test::read_text(f);
    };
    auto wait_for = [&](const std::string& part, bool colour = false) {
        auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (std::chrono::steady_clock::now() < end) {
            if (has(screen(colour), part)) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        WARN("waited for '" << part << "'; the screen:\n" << screen(colour));
        return false;
    };
    // text is typed literally (tmux reads a ';' at the end of an argument as its own separator)
    auto type = [&](const std::string& text) {
        std::string t = text;
        if (!t.empty() && t.back() == ';') t = t.substr(0, t.size() - 1) + "\\;";
        std::system((tmux + " send-keys -l " + quote(t)).c_str());
    };
    auto key = [&](const std::string& k) { std::system((tmux + " send-keys " + k).c_str()); };

    REQUIRE(wait_for("isf>")); // (capture-pane drops the spaces at the end of a line)
    type("surface = sphere(p, 1);");
    key("Enter");
    REQUIRE(wait_for("defined surface; compiled in"));
    // the preview at the top: 24-bit colour half blocks, a lit sphere, and its status line
    REQUIRE(wait_for("isfc repl: shade,"));
    CHECK(wait_for("done"));
    std::string colour = screen(true);
    CHECK(has(colour, "\xe2\x96\x80"));
    CHECK(has(colour, "\x1b[38;2;"));
    // a two-line input: the continuation prompt
    type("let k =");
    key("Enter");
    REQUIRE(wait_for("...>"));
    type("0.5;");
    key("Enter");
    REQUIRE(wait_for("defined k; compiled"));
    // an error, with its caret
    type("surface = q;");
    key("Enter");
    REQUIRE(wait_for("isfc: repl: not changed; the last good surface stays"));
    CHECK(has(screen(), "<stdin>:4:11: error: unknown name 'q'"));
    // Ctrl-C drops the line being typed
    REQUIRE(wait_for("isf>\n")); // (the prompt is back: keys typed before it, with a Ctrl-C, the terminal would drop)
    type("surface = sphere(p, 7");
    REQUIRE(wait_for("isf> surface = sphere(p, 7"));
    key("C-c");
    REQUIRE(wait_for("^C"));
    type(":show normal");
    key("Enter");
    REQUIRE(wait_for("showing normal"));
    CHECK(wait_for("isfc repl: normal,"));
    // an unfinished input, then a command at the continuation prompt: the command runs
    type("let broken = (1 +");
    key("Enter");
    REQUIRE(wait_for("...>"));
    type(":render u.png 32 24");
    key("Enter");
    REQUIRE(wait_for("wrote u.png (32x24, "));
    CHECK(has(screen(), "(the unfinished input from line 6 is dropped: it never reached the session)"));
    // a line no further line can finish ends at once, with its errors
    type("@@@ broken");
    key("Enter");
    REQUIRE(wait_for("<stdin>:8:1: error: unexpected character '@'"));
    // history keeps a two-line input as one entry: Up brings back both lines
    type("let m =");
    key("Enter");
    REQUIRE(wait_for("...>"));
    type("0.25;");
    key("Enter");
    REQUIRE(wait_for("defined m; compiled"));
    REQUIRE(wait_for("isf>\n"));
    key("Up");
    REQUIRE(wait_for("isf> let m =\n0.25;"));
    key("C-u");
    // keys typed while a command runs: the terminal does not echo them (a frame being drawn would take
    // them into the image); libedit echoes them on the prompt's line once it reads them
    std::string pane_tty = [&] {
        std::string f = d + "/tty";
        std::system((tmux + " display -p '#{pane_tty}' > " + quote(f)).c_str());
        std::string t = isf::test::read_text(f);
        while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
        return t;
    }();
    REQUIRE(!pane_tty.empty());
    auto echo_in = [](const std::string& f) {
        std::string t = " " + isf::test::read_text(f) + " ";
        for (char& ch : t)
            if (ch == '\n' || ch == ';') ch = ' ';
        return has(t, " -echo ") ? std::string("off") : has(t, " echo ") ? std::string("on") : "unknown:\n" + t;
    };
    auto echo_flag = [&] {
        std::string f = d + "/stty";
        std::system(("stty -F " + quote(pane_tty) + " -a > " + quote(f) + " 2>&1").c_str());
        return echo_in(f);
    };
    REQUIRE(wait_for("isf>\n"));
    type(":render slow.png 1200 1200");
    key("Enter");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    bool rendering = !exists(d + "/slow.png");
    CHECK(echo_flag() == "off");
    for (int i = 0; i < 40; i++) {
        type("zz");
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    REQUIRE(wait_for("wrote slow.png (1200x1200, "));
    REQUIRE(wait_for("isf> zzzz"));
    {
        // the preview's rows (above the prompt's region) hold the image and its status line only
        std::string sc = screen();
        size_t status_at = sc.find("isfc repl: ");
        REQUIRE(status_at != std::string::npos);
        CHECK(sc.substr(0, status_at).find('z') == std::string::npos);
    }
    INFO("the render was " << (rendering ? "still running" : "already done") << " when the keys were typed");
    key("C-u");
    type(":save s.isf");
    key("Enter");
    REQUIRE(wait_for("saved s.isf"));
    type(":quit");
    key("Enter");
    auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!exists(d + "/status") && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    CHECK(isf::test::read_text(d + "/status") == "EXIT=0\n");
    // the line dropped by Ctrl-C, the dropped unfinished input and the broken line never reached the session
    CHECK(isf::test::read_text(d + "/s.isf") == "// saved by isfc repl\nsurface = sphere(p, 1);\nlet k =\n0.5;\nlet m =\n0.25;\n");
    // the history file: the two-line input is one entry (libedit writes its newline as \012)
    std::string hist = isf::test::read_text(d + "/.isfc_history");
    INFO("history:\n" << hist);
    CHECK(has(hist, "\nlet\\040m\\040=\\0120.25;\n"));
    CHECK(has(hist, "\n:render\\040u.png\\04032\\04024\n"));
    CHECK(!has(hist, "\n0.25;\n"));
    // the terminal as it was: echo back on after the REPL
    CHECK(echo_in(d + "/stty_after") == "on");
}
