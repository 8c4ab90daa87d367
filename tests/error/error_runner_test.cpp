// The error tests: every tests/error/*.isf must fail to compile with exactly the errors written in its
// comments.
//
// The rule.  A file names each error it expects on a line of its own (usually a comment):
//
//     // expect: LINE:COL: error: MESSAGE
//
// The file is compiled with compile_source(NAME, text), where NAME is the bare file name (e.g.
// "unknown_name.isf"), and the diagnostics are formatted as the CLI prints them.  Then:
//   * each expectation must match a different error, in any order: the error's header line in the
//     formatted output, "NAME:LINE:COL: error: ...", must begin with "NAME:" followed by the text after
//     "expect: " (so MESSAGE may be a prefix of the real message, never a mere substring);
//   * the number of errors reported must equal the number of expectations (notes are not counted);
//   * a file without any "expect:" line is a failure, and so is one that compiles;
//   * every diagnostic in the output has the form "FILE:LINE:COL: error|note: MESSAGE", then the
//     source line (control characters shown as spaces, bytes of broken UTF-8 as '?'; a long line may be cut to a window that starts
//     with "..."), then a caret line ('^' and '~' after spaces or tabs) whose '^' stands under the
//     character at COL; with more than one error the output ends in "N errors generated.".
// Every mismatch is reported with the file name and the full diagnostics.
#include <catch2/catch.hpp>

#include "support.hpp"

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

using namespace isf;
namespace fs = std::filesystem;

namespace {

std::vector<std::string> split_lines(const std::string& text) {
    std::vector<std::string> lines;
    size_t start = 0;
    while (start <= text.size()) {
        size_t nl = text.find('\n', start);
        if (nl == std::string::npos) nl = text.size();
        std::string line = text.substr(start, nl - start);
        while (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(line);
        start = nl + 1;
    }
    return lines;
}

// The expectations of a file: the text after "expect:" (trimmed), on each line that has it.
std::vector<std::string> expectations(const std::string& text) {
    std::vector<std::string> out;
    for (const std::string& line : split_lines(text)) {
        size_t at = line.find("// expect:");
        if (at == std::string::npos) continue;
        std::string e = line.substr(at + 10);
        size_t b = e.find_first_not_of(" \t");
        size_t end = e.find_last_not_of(" \t");
        out.push_back(b == std::string::npos ? std::string() : e.substr(b, end - b + 1));
    }
    return out;
}

// The code points of a line (each a string of its bytes: a lead byte and its continuation bytes),
// with control characters replaced by a space, as the diagnostics show them.
std::vector<std::string> code_points(const std::string& line) {
    std::vector<std::string> cps;
    for (unsigned char ch : line) {
        if ((ch & 0xC0) == 0x80 && !cps.empty()) {
            cps.back() += char(ch);
            continue;
        }
        cps.emplace_back(1, (ch < 0x20 && ch != '\t') || ch == 0x7f ? ' ' : char(ch));
    }
    return cps;
}

bool parse_header(const std::string& line, std::string& file, int& ln, int& col, std::string& kind, std::string& msg) {
    // FILE:LINE:COL: KIND: MESSAGE; FILE may itself contain ':' only as "<prelude>" does not
    for (const char* k : {": error: ", ": note: ", ": warning: "}) {
        size_t kp = line.find(k);
        if (kp == std::string::npos) continue;
        std::string loc = line.substr(0, kp);
        size_t c2 = loc.rfind(':');
        if (c2 == std::string::npos || c2 == 0) return false;
        size_t c1 = loc.rfind(':', c2 - 1);
        if (c1 == std::string::npos) return false;
        std::string l = loc.substr(c1 + 1, c2 - c1 - 1), c = loc.substr(c2 + 1);
        if (l.empty() || c.empty() || l.find_first_not_of("0123456789") != std::string::npos ||
            c.find_first_not_of("0123456789") != std::string::npos)
            return false;
        file = loc.substr(0, c1);
        ln = std::stoi(l);
        col = std::stoi(c);
        kind = std::string(k).substr(2, std::string(k).size() - 4);
        msg = line.substr(kp + std::string(k).size());
        return true;
    }
    return false;
}

// Checks the shape of the formatted diagnostics; returns the problems found ("" if none).
std::string check_format(const std::string& out, const std::string& name, const std::string& text, size_t errors) {
    std::vector<std::string> lines = split_lines(out);
    if (!lines.empty() && lines.back().empty()) lines.pop_back();
    std::vector<std::string> file_lines = split_lines(text), prelude_lines = split_lines(prelude_source());
    std::string problems;
    size_t i = 0, headers = 0;
    while (i < lines.size()) {
        if (errors > 1 && i + 1 == lines.size() && lines[i] == std::to_string(errors) + " errors generated.") {
            i++;
            continue;
        }
        std::string file, kind, msg;
        int ln = 0, col = 0;
        if (!parse_header(lines[i], file, ln, col, kind, msg)) {
            problems += "  not a diagnostic header 'FILE:LINE:COL: error: ...': '" + lines[i] + "'\n";
            i++;
            continue;
        }
        headers += kind == "error";
        if (kind == "error" && file != name) problems += "  an error in another file: '" + lines[i] + "'\n";
        const std::vector<std::string>* src = file == name ? &file_lines : file == "<prelude>" ? &prelude_lines : nullptr;
        if (!src) {
            problems += "  unknown file in '" + lines[i] + "'\n";
            i++;
            continue;
        }
        if (i + 2 >= lines.size()) {
            problems += "  '" + lines[i] + "' is not followed by the source line and a caret line\n";
            break;
        }
        const std::string& shown = lines[i + 1];
        const std::string& caret = lines[i + 2];
        size_t hat = caret.find('^');
        bool caret_ok = hat != std::string::npos && caret.find_first_not_of(" \t") == hat &&
                        caret.find_first_not_of('~', hat + 1) == std::string::npos;
        if (!caret_ok) problems += "  no caret line after '" + lines[i] + "': '" + caret + "'\n";
        if (ln < 1 || size_t(ln) > src->size()) {
            problems += "  line out of range in '" + lines[i] + "'\n";
        } else if (caret_ok) {
            std::vector<std::string> actual = code_points((*src)[ln - 1]);
            std::vector<std::string> seen = code_points(shown);
            size_t at = size_t(col - 1); // code points before the error
            // the caret line has one character per code point of the shown line
            bool window = shown.rfind("...", 0) == 0 && (*src)[ln - 1].rfind("...", 0) != 0;
            size_t skip = window ? 3 : 0;           // the "..." of a window
            size_t before = hat >= skip ? hat - skip : 0; // code points shown before the caret
            bool ok = hat >= skip && at >= before;
            size_t first = ok ? at - before : 0; // the first code point of the line shown
            if (ok && !window) ok = first == 0;
            // the shown line is the source line from `first` on (cut after a few hundred characters)
            for (size_t k = skip; ok && k < seen.size(); k++)
                ok = first + k - skip < actual.size() &&
                     (seen[k] == actual[first + k - skip] ||
                      // a byte of broken UTF-8 is shown as '?'
                      (seen[k] == "?" && actual[first + k - skip].size() == 1 && uint8_t(actual[first + k - skip][0]) >= 0x80));
            if (ok && seen.size() - skip < actual.size() - first) ok = seen.size() >= 300;
            if (!ok)
                problems += "  the line after '" + lines[i] + "' is not source line " + std::to_string(ln) +
                            " with the caret under column " + std::to_string(col) + ":\n" + shown + "\n" + caret + "\n";
        }
        i += 3;
    }
    if (errors > 1 && (lines.empty() || lines.back() != std::to_string(errors) + " errors generated."))
        problems += "  the output does not end in '" + std::to_string(errors) + " errors generated.'\n";
    if (headers != errors)
        problems += "  the output shows " + std::to_string(headers) + " errors, the diagnostics count " + std::to_string(errors) + "\n";
    return problems;
}

// Everything wrong with one error file; "" when it passes.
std::string check_error_file(const std::string& name, const std::string& text) {
    std::vector<std::string> want = expectations(text);
    if (want.empty()) return "  no '// expect: LINE:COL: error: MESSAGE' line in the file\n";
    auto r = compile_source(name, text);
    std::string out = r->messages();
    std::string problems;
    if (r->ok) problems += "  the file compiles, but errors are expected\n";
    // the error header lines of the output, "NAME:LINE:COL: error: ..."
    std::vector<std::string> got;
    for (const std::string& line : split_lines(out)) {
        std::string file, kind, msg;
        int ln, col;
        if (parse_header(line, file, ln, col, kind, msg) && kind == "error") got.push_back(line);
    }
    std::vector<bool> used(got.size(), false);
    for (const std::string& w : want) {
        std::string prefix = name + ":" + w;
        bool found = false;
        for (size_t k = 0; k < got.size() && !found; k++) {
            if (!used[k] && got[k].rfind(prefix, 0) == 0) used[k] = found = true;
        }
        if (!found) problems += "  expected, not reported: '" + prefix + "'\n";
    }
    for (size_t k = 0; k < got.size(); k++)
        if (!used[k]) problems += "  reported, not expected: '" + got[k] + "'\n";
    size_t count = r->diags.error_count();
    if (count != want.size())
        problems += "  " + std::to_string(count) + " errors reported, " + std::to_string(want.size()) + " expected\n";
    problems += check_format(out, name, text, count);
    if (!problems.empty()) problems += "  the diagnostics were:\n" + out;
    return problems;
}

std::vector<fs::path> error_files() {
    std::vector<fs::path> files;
    fs::path dir = fs::path(ISF_SOURCE_DIR) / "tests" / "error";
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.is_regular_file() && entry.path().extension() == ".isf") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

} // namespace

TEST_CASE("every tests/error/*.isf reports exactly its expected errors", "[error]") {
    std::vector<fs::path> files = error_files();
    CHECK(files.size() >= 25);
    size_t failed = 0;
    for (const fs::path& f : files) {
        std::string name = f.filename().string();
        std::string problems = check_error_file(name, isf::test::read_text(f.string()));
        if (!problems.empty()) failed++;
        INFO(name + ":\n" + problems);
        CHECK(problems.empty());
    }
    CHECK(failed == 0);
}

// The runner itself must be able to fail: wrong positions, wrong messages, missing or extra errors.
TEST_CASE("the error runner rejects wrong expectations", "[error]") {
    const std::string good = "surface = radus;\n// expect: 1:11: error: unknown name 'radus'\n";
    CHECK(check_error_file("g.isf", good) == "");
    // a message prefix is enough, a substring is not
    CHECK(check_error_file("g.isf", "surface = radus;\n// expect: 1:11: error: unknown name\n") == "");
    CHECK(check_error_file("g.isf", "surface = radus;\n// expect: 1:11: error: name 'radus'\n") != "");
    // no expectation at all
    CHECK(check_error_file("g.isf", "surface = radus;\n") == "  no '// expect: LINE:COL: error: MESSAGE' line in the file\n");
    // wrong line, wrong column, wrong message
    CHECK(check_error_file("g.isf", "surface = radus;\n// expect: 2:11: error: unknown name 'radus'\n") != "");
    CHECK(check_error_file("g.isf", "surface = radus;\n// expect: 1:12: error: unknown name 'radus'\n") != "");
    CHECK(check_error_file("g.isf", "surface = radus;\n// expect: 1:11: error: unknown function\n") != "");
    // one error missing from the expectations, or one expected too many
    std::string two = "surface = aa + bb;\n// expect: 1:11: error: unknown name 'aa'\n";
    CHECK(check_error_file("g.isf", two).find("reported, not expected: 'g.isf:1:16: error: unknown name 'bb'") !=
          std::string::npos);
    CHECK(check_error_file("g.isf", good + "// expect: 1:11: error: unknown name 'radus'\n").find("1 errors reported, 2 expected") !=
          std::string::npos);
    // a file that compiles
    CHECK(check_error_file("g.isf", "surface = x;\n// expect: 1:1: error: x\n").find("the file compiles") != std::string::npos);
    // the format check: a caret in the wrong place, a missing source line
    std::string text = "surface = radus;\n";
    CHECK(check_format("g.isf:1:11: error: m\nsurface = radus;\n          ^~~~~\n", "g.isf", text, 1) == "");
    CHECK(check_format("g.isf:1:11: error: m\nsurface = radus;\n         ^~~~~\n", "g.isf", text, 1) != "");
    CHECK(check_format("g.isf:1:11: error: m\n          ^~~~~\n", "g.isf", text, 1) != "");
    CHECK(check_format("g.isf:1:11: error: m\nsurface = radus;\n", "g.isf", text, 1) != "");
    CHECK(check_format("g.isf:1:11 error: m\nsurface = radus;\n          ^\n", "g.isf", text, 1) != "");
    CHECK(check_format("g.isf:1:11: error: m\nsurface = radus;\n          ^\ng.isf:1:11: error: m\nsurface = radus;\n          ^\n",
                       "g.isf", text, 2) != ""); // no "2 errors generated."
}

// Long lines are cut to a window, and the caret stays under the right character.
TEST_CASE("diagnostics on a long line keep the caret under the error", "[error]") {
    std::string text = "surface = x";
    for (int i = 0; i < 400; i++) text += " + 1";
    text += " + bad;\n";
    auto r = compile_source("long.isf", text);
    REQUIRE(r->diags.error_count() == 1);
    std::string out = r->messages();
    CHECK(out.rfind("long.isf:1:1615: error: unknown name 'bad'\n", 0) == 0);
    CHECK(check_format(out, "long.isf", text, 1) == "");
    std::vector<std::string> lines = split_lines(out);
    REQUIRE(lines.size() >= 3);
    size_t hat = lines[2].find('^');
    REQUIRE(hat != std::string::npos);
    CHECK(lines[1].substr(hat, 3) == "bad");
}
