// Every example in lang/REFERENCE.md compiles: each ```isf block is a whole file (it has a surface),
// declarations (a surface is added), or an expression (tried as a scalar, as length() of a vec3, and
// as an if-condition).  Each ```isf-error block must fail, with the message of its `// error:` comment.
#include "support.hpp"

#include <catch2/catch.hpp>

#include <regex>

using namespace isf;
using namespace isf::test;

TEST_CASE("Every example in lang/REFERENCE.md compiles", "[unit][reference]") {
    std::string doc = read_text(source_path("lang/REFERENCE.md"));
    std::regex block("```(isf(?:-error)?)\\n([\\s\\S]*?)```");
    std::regex surface_line("(^|\\n)\\s*surface\\s*=");
    std::regex decl("^\\s*(let|fn|param|camera|light|image|bounds)\\b");
    std::regex comment("//[^\\n]*");
    std::regex error_comment("//\\s*error:\\s*([^\\n]*)");
    int blocks = 0;
    for (auto it = std::sregex_iterator(doc.begin(), doc.end(), block); it != std::sregex_iterator(); ++it) {
        std::string kind = (*it)[1], body = (*it)[2];
        blocks++;
        std::string code = std::regex_replace(body, comment, "");
        std::vector<std::string> candidates;
        if (std::regex_search(code, surface_line))
            candidates = {body};
        else if (std::regex_search(code, decl))
            candidates = {body + "\nsurface = length(p) - 1;\n"};
        else
            candidates = {"surface = (\n" + body + "\n);\n", "surface = length(\n" + body + "\n);\n",
                          "surface = if (\n" + body + "\n) then 1 else 0;\n"};
        std::vector<std::string> errors;
        bool ok = false;
        for (const std::string& c : candidates) {
            std::string e = compile_errors(c, "reference.isf");
            ok |= e.empty();
            errors.push_back(e);
        }
        INFO("block " << blocks << ":\n" << body);
        if (kind == "isf") {
            INFO("diagnostics:\n" << errors[0]);
            CHECK(ok);
        } else {
            CHECK_FALSE(ok);
            std::smatch m;
            if (std::regex_search(body, m, error_comment)) {
                bool found = false;
                for (const std::string& e : errors) found |= e.find(m[1].str()) != std::string::npos;
                INFO("want: " << m[1].str());
                CHECK(found);
            }
        }
    }
    CHECK(blocks >= 40);
}
