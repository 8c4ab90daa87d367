#include "pipeline.hpp"

#include "passes/passes.hpp"

#include <stdexcept>

namespace isf {

Graph run_pipeline(Graph g, const PipelineOptions& opt, const std::function<void(const char*, const Graph&)>& after_each) {
    auto step = [&](const char* name, Graph (*pass)(const Graph&)) {
        g = pass(g);
        std::string bad = g.verify();
        if (!bad.empty()) throw std::logic_error(std::string("internal error after pass ") + name + ": " + bad);
        if (after_each) after_each(name, g);
    };
    step("dce", eliminate_dead_code);
    if (opt.lod) step("lod", add_level_of_detail);
    for (int round = 0; round < opt.max_rounds; round++) {
        size_t before = g.size();
        std::vector<Node> snapshot = g.nodes;
        step("fold", fold_constants);
        step("simplify", simplify);
        step("cse", eliminate_common_subexpressions);
        step("dce", eliminate_dead_code);
        if (g.size() == before && g.nodes == snapshot) break;
    }
    step("balance", balance_minmax);
    return g;
}

} // namespace isf
