#include "prune.hpp"

namespace isf {

PruneTable prune_table(const Graph& g) {
    PruneTable t;
    size_t n = g.size();
    t.output = g.outputs.empty() ? 0 : g.outputs[0];
    t.args.assign(ISF_NODE_ARGS * n, ISF_NO_ARG);
    t.choice_of.assign(n, -1);
    for (uint32_t i = 0; i < n; i++) {
        const Node& nd = g.nodes[i];
        int ar = op_arity(nd.op);
        for (int k = 0; k < ar; k++) t.args[ISF_NODE_ARGS * i + k] = arg(nd, k);
        if (op_is_choice(nd.op)) {
            t.choice_of[i] = int32_t(t.choices.size());
            if (nd.op == Op::Select) t.choices.push_back(isf_choice{i, nd.b, nd.c});
            else t.choices.push_back(isf_choice{i, nd.a, nd.b});
        }
    }
    // Nodes computed under every specialisation: reached from the output without passing an operand of
    // a choice (a choice's operands may all be dead: select's condition too, once it is decided).
    std::vector<uint8_t> always(n, 0);
    if (n) always[t.output] = 1;
    for (uint32_t i = uint32_t(n); i-- > 0;) {
        if (!always[i] || t.choice_of[i] >= 0) continue;
        for (int k = 0; k < ISF_NODE_ARGS; k++)
            if (t.args[ISF_NODE_ARGS * i + k] != ISF_NO_ARG) always[t.args[ISF_NODE_ARGS * i + k]] = 1;
    }
    t.prunable.assign(n, 0);
    if (!t.choices.empty())
        for (size_t i = 0; i < n; i++) t.prunable[i] = !always[i];
    // guards: through single users that are not choices (a choice's operand may be dead while it lives)
    std::vector<uint32_t> users(n, 0), user(n, ISF_NO_ARG);
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < ISF_NODE_ARGS; k++) {
            uint32_t a = t.args[ISF_NODE_ARGS * i + k];
            if (a == ISF_NO_ARG) continue;
            if (user[a] != i) users[a]++; // (an argument used twice by one node counts once)
            user[a] = i;
        }
    t.guard.resize(n);
    for (uint32_t i = uint32_t(n); i-- > 0;) {
        t.guard[i] = i;
        if (users[i] == 1 && i != t.output && t.choice_of[user[i]] < 0 && t.prunable[user[i]]) t.guard[i] = t.guard[user[i]];
    }
    // segments: maximal runs of consecutive nodes with the same guard (ISF_NO_ARG: not prunable)
    for (uint32_t i = 0; i < n; i++) {
        uint32_t g = t.prunable[i] ? t.guard[i] : ISF_NO_ARG;
        if (i == 0 || g != t.seg_guard.back()) {
            t.seg_start.push_back(i);
            t.seg_guard.push_back(g);
        }
    }
    return t;
}

} // namespace isf
