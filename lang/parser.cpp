#include "parser.hpp"

#include <algorithm>
#include <string>

namespace isf {

const char* type_name(Type t) {
    switch (t) {
    case Type::Scalar: return "scalar";
    case Type::Vec3: return "vec3";
    case Type::Bool: return "bool";
    }
    return "?";
}

const char* binary_op_text(BinaryOp op) {
    switch (op) {
    case BinaryOp::Add: return "+";
    case BinaryOp::Sub: return "-";
    case BinaryOp::Mul: return "*";
    case BinaryOp::Div: return "/";
    case BinaryOp::Pow: return "^";
    case BinaryOp::Lt: return "<";
    case BinaryOp::Le: return "<=";
    case BinaryOp::Gt: return ">";
    case BinaryOp::Ge: return ">=";
    case BinaryOp::Eq: return "==";
    case BinaryOp::Ne: return "!=";
    case BinaryOp::And: return "and";
    case BinaryOp::Or: return "or";
    }
    return "?";
}

const char* settings_name(SettingsBlock::Kind k) {
    switch (k) {
    case SettingsBlock::Kind::Camera: return "camera";
    case SettingsBlock::Kind::Light: return "light";
    case SettingsBlock::Kind::Image: return "image";
    case SettingsBlock::Kind::BoundsSphere: return "bounds sphere";
    case SettingsBlock::Kind::BoundsBox: return "bounds box";
    }
    return "?";
}

namespace {

struct ParseError {}; // unwinds to the item level for recovery

class Parser {
  public:
    Parser(const SourceManager& sm, uint32_t file, Diagnostics& diags, ParseLimits limits)
        : diags_(diags), limits_(limits) {
        toks_ = lex(sm, file, diags);
    }

    // program := item*
    Program program() {
        Program prog;
        while (!at(Tok::End)) {
            size_t before = pos_;
            item_start_ = pos_;
            partial_.reset();
            try {
                item(prog);
            } catch (ParseError&) {
                if (partial_) prog.items.push_back(std::move(*partial_));
                partial_.reset();
                synchronize();
            }
            if (pos_ == before) pos_++; // always make progress
        }
        return prog;
    }

  private:
    std::vector<Token> toks_;
    size_t pos_ = 0;
    Diagnostics& diags_;
    ParseLimits limits_;
    uint32_t depth_ = 0;
    bool depth_reported_ = false;
    size_t item_start_ = 0; // the first token of the item being parsed
    // A top-level let, param or fn whose name (and parameters) were read before a syntax error: it is
    // kept with a placeholder value, so that its uses do not also report "unknown name".  (Only
    // reached with errors, so the placeholder is never lowered.)
    std::optional<Item> partial_;

    const Token& peek(size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
    bool at(Tok t) const { return peek().kind == t; }
    const Token& advance() {
        const Token& t = toks_[pos_];
        if (pos_ + 1 < toks_.size()) pos_++;
        return t;
    }
    bool accept(Tok t) {
        if (!at(t)) return false;
        advance();
        return true;
    }
    // Reports an error, except at an invalid token: the lexer has reported that one already.
    void report(Span span, std::string msg) {
        if (at(Tok::Error) && span.begin == peek().span.begin) return;
        diags_.error(span, std::move(msg));
    }
    [[noreturn]] void fail(Span span, std::string msg) {
        report(span, std::move(msg));
        throw ParseError{};
    }
    // Keywords that begin a top-level item; all but 'let' never occur inside an expression.
    bool at_item_keyword(bool with_let) const {
        Tok k = peek().kind;
        return (with_let && k == Tok::KwLet) || k == Tok::KwFn || k == Tok::KwParam || k == Tok::KwSurface ||
               k == Tok::KwCamera || k == Tok::KwLight || k == Tok::KwImage || k == Tok::KwBounds;
    }
    ExprPtr placeholder(Span at) { return make(Expr::Kind::Number, at); }
    std::string found() const {
        const Token& t = peek();
        if (t.kind == Tok::End) return "end of file";
        if (t.kind == Tok::Number || t.kind == Tok::Ident) return "'" + std::string(t.text) + "'";
        return token_name(t.kind);
    }
    const Token& expect(Tok t, const char* context) {
        if (!at(t)) fail(peek().span, std::string("expected ") + token_name(t) + " " + context + ", found " + found());
        return advance();
    }
    // Skips to the start of the next item: past a ';' outside braces or a '}' that closes the braces
    // (counting those the failed item opened already), or to a keyword that begins an item ('let'
    // only outside braces: blocks hold lets).  A ';' never occurs inside '(' or '['.
    void synchronize() {
        int braces = 0;
        for (size_t i = item_start_; i < pos_; i++) {
            if (toks_[i].kind == Tok::LBrace) braces++;
            if (toks_[i].kind == Tok::RBrace && braces > 0) braces--;
        }
        while (!at(Tok::End)) {
            if (at_item_keyword(braces == 0)) return;
            Tok k = advance().kind;
            if (k == Tok::LBrace) braces++;
            if (k == Tok::RBrace) {
                if (braces > 0) braces--;
                if (braces == 0) {
                    accept(Tok::Semi);
                    return;
                }
            }
            if (k == Tok::Semi && braces == 0) return;
        }
    }

    struct DepthGuard {
        Parser& p;
        DepthGuard(Parser& p, Span at) : p(p) {
            if (++p.depth_ > p.limits_.max_depth) p.too_deep(at);
        }
        ~DepthGuard() { p.depth_--; }
    };
    [[noreturn]] void too_deep(Span at, bool chain = false) {
        if (!depth_reported_)
            diags_.error(at, chain ? "expression is too long: a chain of more than " + std::to_string(limits_.max_depth) +
                                         " operators nests too deeply (the limit is " +
                                         std::to_string(limits_.max_depth) + " levels); split it with 'let'"
                                   : "expression is nested too deeply (the limit is " +
                                         std::to_string(limits_.max_depth) + " levels)");
        depth_reported_ = true;
        throw ParseError{};
    }

    ExprPtr make(Expr::Kind k, Span s) { return std::make_unique<Expr>(k, s); }
    // Every composite node's height is checked: later passes recurse over the tree, so its height
    // (not only the parser's own recursion) must stay bounded.  Operator chains build deep trees
    // without deep recursion here.
    ExprPtr sealed(ExprPtr e) {
        uint32_t d = 0;
        for (const ExprPtr& a : e->args) d = std::max(d, a->depth);
        for (const LetDecl& l : e->lets) d = std::max(d, l.value->depth);
        e->depth = d + 1;
        if (e->depth > limits_.max_depth)
            too_deep(e->span, e->kind == Expr::Kind::Binary && e->args[0]->kind == Expr::Kind::Binary &&
                                  e->args[0]->depth + 1 == e->depth);
        return e;
    }
    ExprPtr binary(BinaryOp op, ExprPtr l, ExprPtr r, uint32_t& chain) {
        (void)chain;
        auto e = make(Expr::Kind::Binary, Span::merge(l->span, r->span));
        e->bop = op;
        e->args.push_back(std::move(l));
        e->args.push_back(std::move(r));
        return sealed(std::move(e));
    }

    // item := let | param | fn | surface | settings
    void item(Program& prog) {
        switch (peek().kind) {
        case Tok::KwLet: prog.items.emplace_back(let_decl(true)); return;
        case Tok::KwParam: prog.items.emplace_back(param_decl()); return;
        case Tok::KwFn: prog.items.emplace_back(fn_decl()); return;
        case Tok::KwSurface: prog.items.emplace_back(surface_decl()); return;
        case Tok::KwCamera:
        case Tok::KwLight:
        case Tok::KwImage:
        case Tok::KwBounds: prog.items.emplace_back(settings()); return;
        default:
            fail(peek().span, "expected a declaration ('let', 'fn', 'param', 'surface', 'camera', 'light', "
                              "'image' or 'bounds'), found " + found());
        }
    }

    // let := 'let' IDENT '=' expr ';'
    LetDecl let_decl(bool top = false) {
        Span kw = advance().span;
        const Token& name = expect(Tok::Ident, "after 'let'");
        LetDecl d{std::string(name.text), name.span, nullptr, kw};
        if (top) partial_ = LetDecl{d.name, d.name_span, placeholder(d.name_span), kw};
        expect(Tok::Assign, "after the name of the binding");
        d.value = expr();
        d.span = Span::merge(kw, d.value->span);
        expect(Tok::Semi, "after the value of 'let'");
        return d;
    }

    // param := 'param' IDENT '=' expr ';'
    ParamDecl param_decl() {
        Span kw = advance().span;
        const Token& name = expect(Tok::Ident, "after 'param'");
        ParamDecl d{std::string(name.text), name.span, nullptr, kw};
        partial_ = ParamDecl{d.name, d.name_span, placeholder(d.name_span), kw};
        expect(Tok::Assign, "after the name of the param (a param needs a default value)");
        d.value = expr();
        d.span = Span::merge(kw, d.value->span);
        expect(Tok::Semi, "after the value of 'param'");
        return d;
    }

    // fn := 'fn' IDENT '(' [fparam (',' fparam)*] ')' ('=' expr ';' | block)
    // fparam := IDENT [':' ('scalar' | 'vec3')]
    FnDecl fn_decl() {
        Span kw = advance().span;
        const Token& name = expect(Tok::Ident, "after 'fn'");
        FnDecl f{std::string(name.text), name.span, {}, nullptr, kw};
        expect(Tok::LParen, "after the function name");
        if (!at(Tok::RParen)) {
            do {
                const Token& pn = expect(Tok::Ident, "(a parameter name)");
                FnParam p{std::string(pn.text), pn.span, std::nullopt};
                if (accept(Tok::Colon)) {
                    const Token& tn = expect(Tok::Ident, "(a type: 'scalar' or 'vec3') after ':'");
                    if (tn.text == "scalar")
                        p.type = Type::Scalar;
                    else if (tn.text == "vec3")
                        p.type = Type::Vec3;
                    else
                        fail(tn.span, "unknown type '" + std::string(tn.text) + "' (the types are 'scalar' and 'vec3')");
                }
                f.params.push_back(std::move(p));
            } while (accept(Tok::Comma));
        }
        expect(Tok::RParen, "after the parameters");
        partial_ = FnDecl{f.name, f.name_span, f.params, placeholder(f.name_span), kw};
        if (at(Tok::LBrace)) {
            f.body = block();
        } else {
            expect(Tok::Assign, "or '{' after the parameters of a function");
            f.body = expr();
            expect(Tok::Semi, "after the body of a function");
        }
        f.span = Span::merge(kw, f.body->span);
        return f;
    }

    // surface := 'surface' '=' expr ';'
    SurfaceDecl surface_decl() {
        Span kw = advance().span;
        expect(Tok::Assign, "after 'surface'");
        SurfaceDecl s{expr(), kw};
        s.span = Span::merge(kw, s.value->span);
        expect(Tok::Semi, "after the surface expression");
        return s;
    }

    // settings := ('camera' | 'light' | 'image' | 'bounds' ('sphere' | 'box')) '{' (IDENT '=' expr ';')* '}'
    SettingsBlock settings() {
        const Token& kw = advance();
        SettingsBlock b{SettingsBlock::Kind::Camera, kw.span, {}};
        switch (kw.kind) {
        case Tok::KwCamera: b.kind = SettingsBlock::Kind::Camera; break;
        case Tok::KwLight: b.kind = SettingsBlock::Kind::Light; break;
        case Tok::KwImage: b.kind = SettingsBlock::Kind::Image; break;
        default: {
            const Token& shape = expect(Tok::Ident, "(the shape 'sphere' or 'box') after 'bounds'");
            if (shape.text == "sphere")
                b.kind = SettingsBlock::Kind::BoundsSphere;
            else if (shape.text == "box")
                b.kind = SettingsBlock::Kind::BoundsBox;
            else
                fail(shape.span, "unknown bounds shape '" + std::string(shape.text) + "' (use 'sphere' or 'box')");
            b.span = Span::merge(kw.span, shape.span);
        }
        }
        expect(Tok::LBrace, (std::string("after '") + settings_name(b.kind) + "'").c_str());
        while (!at(Tok::RBrace) && !at(Tok::End) && !at_item_keyword(true)) {
            try {
                const Token& key = expect(Tok::Ident, "(a setting name)");
                Setting s{std::string(key.text), key.span, nullptr};
                expect(Tok::Assign, "after the setting name");
                s.value = expr();
                expect(Tok::Semi, "after the setting's value");
                b.fields.push_back(std::move(s));
            } catch (ParseError&) {
                // skip to the end of this setting
                while (!at(Tok::Semi) && !at(Tok::RBrace) && !at(Tok::End) && !at_item_keyword(true)) advance();
                accept(Tok::Semi);
            }
        }
        if (!at(Tok::RBrace)) {
            // a missing '}': keep the settings read so far and go on with the next item
            report(peek().span, std::string("expected '}' to close '") + settings_name(b.kind) + "', found " + found());
            return b;
        }
        advance();
        return b;
    }

    // block := '{' ('let' IDENT '=' expr ';')* expr '}'
    ExprPtr block() {
        Span open = advance().span;
        DepthGuard g(*this, open);
        auto e = make(Expr::Kind::Block, open);
        while (at(Tok::KwLet)) e->lets.push_back(let_decl());
        if (at(Tok::RBrace))
            fail(peek().span, "a block must end with an expression (its value)");
        e->args.push_back(expr());
        const Token& close = expect(Tok::RBrace, "to close the block (a block holds 'let's and then one expression)");
        e->span = Span::merge(open, close.span);
        return sealed(std::move(e));
    }

    // expr := or
    // (Every construct that nests, '(' '[' '{' calls 'if' 'not' '-' '^', counts one level of depth.)
    ExprPtr expr() { return or_expr(); }

    // or := and ('or' and)*
    ExprPtr or_expr() {
        ExprPtr l = and_expr();
        uint32_t chain = 0;
        while (accept(Tok::KwOr)) l = binary(BinaryOp::Or, std::move(l), and_expr(), chain);
        return l;
    }

    // and := not ('and' not)*
    ExprPtr and_expr() {
        ExprPtr l = not_expr();
        uint32_t chain = 0;
        while (accept(Tok::KwAnd)) l = binary(BinaryOp::And, std::move(l), not_expr(), chain);
        return l;
    }

    // not := 'not' not | cmp
    ExprPtr not_expr() {
        if (at(Tok::KwNot)) {
            Span s = advance().span;
            DepthGuard g(*this, s);
            auto e = make(Expr::Kind::Unary, s);
            e->uop = UnaryOp::Not;
            e->args.push_back(not_expr());
            e->span = Span::merge(s, e->args[0]->span);
            return sealed(std::move(e));
        }
        return cmp();
    }

    static bool cmp_op(Tok t, BinaryOp& op) {
        switch (t) {
        case Tok::Lt: op = BinaryOp::Lt; return true;
        case Tok::Le: op = BinaryOp::Le; return true;
        case Tok::Gt: op = BinaryOp::Gt; return true;
        case Tok::Ge: op = BinaryOp::Ge; return true;
        case Tok::EqEq: op = BinaryOp::Eq; return true;
        case Tok::NotEq: op = BinaryOp::Ne; return true;
        default: return false;
        }
    }

    // cmp := sum [cmpop sum]      (comparisons do not chain)
    ExprPtr cmp() {
        ExprPtr l = sum();
        BinaryOp op;
        if (cmp_op(peek().kind, op)) {
            advance();
            uint32_t chain = 0;
            l = binary(op, std::move(l), sum(), chain);
            BinaryOp op2;
            if (cmp_op(peek().kind, op2))
                fail(peek().span, "comparisons do not chain: write 'a < b and b < c'");
        }
        return l;
    }

    // sum := term (('+' | '-') term)*
    ExprPtr sum() {
        ExprPtr l = term();
        uint32_t chain = 0;
        while (at(Tok::Plus) || at(Tok::Minus)) {
            BinaryOp op = advance().kind == Tok::Plus ? BinaryOp::Add : BinaryOp::Sub;
            l = binary(op, std::move(l), term(), chain);
        }
        return l;
    }

    // term := unary (('*' | '/') unary)*
    ExprPtr term() {
        ExprPtr l = unary();
        uint32_t chain = 0;
        while (at(Tok::Star) || at(Tok::Slash)) {
            BinaryOp op = advance().kind == Tok::Star ? BinaryOp::Mul : BinaryOp::Div;
            l = binary(op, std::move(l), unary(), chain);
        }
        return l;
    }

    // unary := '-' unary | power
    ExprPtr unary() {
        if (at(Tok::Minus)) {
            Span s = advance().span;
            DepthGuard g(*this, s);
            auto e = make(Expr::Kind::Unary, s);
            e->uop = UnaryOp::Neg;
            e->args.push_back(unary());
            e->span = Span::merge(s, e->args[0]->span);
            return sealed(std::move(e));
        }
        if (at(Tok::Plus)) fail(peek().span, "unary '+' is not supported");
        return power();
    }

    // power := postfix ['^' unary]      (right-associative; -x^2 is -(x^2))
    ExprPtr power() {
        ExprPtr base = postfix();
        if (at(Tok::Caret)) {
            advance();
            DepthGuard g(*this, base->span);
            uint32_t chain = 0;
            return binary(BinaryOp::Pow, std::move(base), unary(), chain);
        }
        return base;
    }

    // postfix := primary ('.' IDENT)*
    ExprPtr postfix() {
        ExprPtr e = primary();
        uint32_t chain = 0;
        while (at(Tok::Dot)) {
            advance();
            const Token& f = expect(Tok::Ident, "(a component 'x', 'y' or 'z') after '.'");
            (void)chain;
            auto m = make(Expr::Kind::Member, Span::merge(e->span, f.span));
            m->name = std::string(f.text);
            m->name_span = f.span;
            m->args.push_back(std::move(e));
            e = sealed(std::move(m));
        }
        return e;
    }

    // primary := NUMBER | IDENT | IDENT '(' [expr (',' expr)*] ')' | '(' expr ')'
    //          | '[' expr ',' expr ',' expr ']' | block | 'if' expr 'then' expr 'else' expr
    ExprPtr primary() {
        const Token& t = peek();
        switch (t.kind) {
        case Tok::Number: {
            advance();
            auto e = make(Expr::Kind::Number, t.span);
            e->number = t.number;
            return e;
        }
        case Tok::Ident: {
            advance();
            if (at(Tok::LParen)) {
                Span open = advance().span;
                DepthGuard g(*this, open);
                auto e = make(Expr::Kind::Call, t.span);
                e->name = std::string(t.text);
                e->name_span = t.span;
                if (!at(Tok::RParen)) {
                    do e->args.push_back(expr());
                    while (accept(Tok::Comma));
                }
                const Token& close = expect(Tok::RParen, ("to close the call of '" + e->name + "'").c_str());
                e->span = Span::merge(t.span, close.span);
                return sealed(std::move(e));
            }
            auto e = make(Expr::Kind::Name, t.span);
            e->name = std::string(t.text);
            e->name_span = t.span;
            return e;
        }
        case Tok::LParen: {
            Span open = advance().span;
            DepthGuard g(*this, open);
            ExprPtr e = expr();
            expect(Tok::RParen, "to close '('");
            return e;
        }
        case Tok::LBracket: {
            Span open = advance().span;
            DepthGuard g(*this, open);
            auto e = make(Expr::Kind::Vector, open);
            e->args.push_back(expr());
            for (int i = 0; i < 2; i++) {
                if (!at(Tok::Comma))
                    fail(peek().span, "a vector literal has three components: expected ',', found " + found());
                advance();
                e->args.push_back(expr());
            }
            if (at(Tok::Comma)) fail(peek().span, "a vector literal has three components, not more");
            const Token& close = expect(Tok::RBracket, "to close the vector literal");
            e->span = Span::merge(open, close.span);
            return sealed(std::move(e));
        }
        case Tok::LBrace: return block();
        case Tok::KwIf: {
            Span s = advance().span;
            DepthGuard g(*this, s);
            auto e = make(Expr::Kind::If, s);
            e->args.push_back(expr());
            expect(Tok::KwThen, "after the condition of 'if'");
            e->args.push_back(expr());
            expect(Tok::KwElse, "('if' always needs an 'else' branch)");
            e->args.push_back(expr());
            e->span = Span::merge(s, e->args[2]->span);
            return sealed(std::move(e));
        }
        default:
            fail(t.span, "expected an expression, found " + found());
        }
    }
};

} // namespace

Program parse(const SourceManager& sm, uint32_t file, Diagnostics& diags, ParseLimits limits) {
    Parser p(sm, file, diags, limits);
    return p.program();
}

} // namespace isf
