// pbrt-v4 tokens and parameter lists, by hand (Debian 12 has no pbrt parser library). Every error names
// the file, line and column and says what was expected.
#include "scene/pbrt_tokenizer.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/log.h"

namespace rl::pbrt {

namespace {

// Messages quote values, which may be huge: clipped.
std::string clip(const std::string& s) { return s.size() <= 80 ? s : s.substr(0, 80) + "..."; }

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// Canonical spellings of pbrt's type aliases.
std::string canonicalType(const std::string& t) {
    if (t == "point") return "point3";
    if (t == "vector") return "vector3";
    if (t == "normal") return "normal3";
    if (t == "color") return "rgb";
    return t;
}

// Values per element of each numeric type (0: not numeric).
int numericArity(const std::string& t) {
    if (t == "integer" || t == "float" || t == "blackbody") return 1;
    if (t == "point2" || t == "vector2") return 2;
    if (t == "point3" || t == "vector3" || t == "normal3" || t == "rgb") return 3;
    return 0;
}

double parseNumber(const Token& v, Param& p) {
    if (v.kind != TokenKind::Word || !v.isNumber())
        fail(v.loc, p.decl() + " expects numbers, got '" + clip(v.text) + "'");
    errno = 0;
    char* end = nullptr;
    double d = std::strtod(v.text.c_str(), &end);
    if (end != v.text.c_str() + v.text.size()) fail(v.loc, "malformed number '" + clip(v.text) + "' in " + p.decl());
    if (!std::isfinite(d) || std::fabs(d) > 3.4e38)
        fail(v.loc, "'" + clip(v.text) + "' in " + p.decl() + " is not a finite (single-precision) number");
    p.floats.push_back(std::strtof(v.text.c_str(), nullptr));
    return d;
}

}  // namespace

void fail(const Loc& loc, const std::string& msg) { throw SceneError(loc.str() + ": " + msg); }
void warnAt(const Loc& loc, const std::string& msg) { rl::warn(loc.str() + ": " + msg); }

bool Token::isNumber() const {
    if (kind != TokenKind::Word || text.empty()) return false;
    char c = text[0];
    return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.';
}

Tokenizer::Tokenizer(const std::string& path, const Loc* from) : path_(path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (from) fail(*from, "cannot open included file '" + path + "'");
        throw SceneError(path + ": cannot open pbrt file");
    }
    std::stringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
    if (text_.size() >= 2 && uint8_t(text_[0]) == 0x1f && uint8_t(text_[1]) == 0x8b)
        throw SceneError(path + ": gzip-compressed pbrt files are not supported (gunzip it first)");
}

const Token& Tokenizer::peek() {
    if (!peeked_) peeked_ = scan();
    return *peeked_;
}

Token Tokenizer::next() {
    if (peeked_) {
        Token t = std::move(*peeked_);
        peeked_.reset();
        return t;
    }
    return scan();
}

Token Tokenizer::scan() {
    auto advance = [&]() {
        if (text_[pos_] == '\n') {
            ++line_;
            column_ = 1;
        } else {
            ++column_;
        }
        ++pos_;
    };
    for (;;) {
        while (pos_ < text_.size() && isSpace(text_[pos_])) advance();
        if (pos_ < text_.size() && text_[pos_] == '#') {
            while (pos_ < text_.size() && text_[pos_] != '\n') advance();
            continue;
        }
        break;
    }
    Token t;
    t.loc = Loc{path_, line_, column_};
    if (pos_ >= text_.size()) return t;  // End
    char c = text_[pos_];
    if (c == '[' || c == ']') {
        t.kind = c == '[' ? TokenKind::Open : TokenKind::Close;
        t.text = std::string(1, c);
        advance();
        return t;
    }
    if (c == '"') {
        t.kind = TokenKind::String;
        advance();
        for (;;) {
            if (pos_ >= text_.size()) fail(t.loc, "unterminated string (end of file before the closing '\"')");
            char s = text_[pos_];
            if (s == '\n') fail(t.loc, "unterminated string (end of line before the closing '\"')");
            if (s == '"') {
                advance();
                return t;
            }
            if (s == '\\') {
                Loc at{path_, line_, column_};
                advance();
                if (pos_ >= text_.size()) fail(t.loc, "unterminated string (end of file after '\\')");
                char e = text_[pos_];
                switch (e) {
                    case 'b':
                        s = '\b';
                        break;
                    case 'f':
                        s = '\f';
                        break;
                    case 'n':
                        s = '\n';
                        break;
                    case 'r':
                        s = '\r';
                        break;
                    case 't':
                        s = '\t';
                        break;
                    case '\\':
                        s = '\\';
                        break;
                    case '\'':
                        s = '\'';
                        break;
                    case '"':
                        s = '"';
                        break;
                    default:
                        fail(at, std::string("unknown escape '\\") + e + "' in string");
                }
            }
            t.text += s;
            advance();
        }
    }
    t.kind = TokenKind::Word;
    while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '"' && text_[pos_] != '[' &&
           text_[pos_] != ']' && text_[pos_] != '#') {
        t.text += text_[pos_];
        advance();
    }
    return t;
}

Params Params::parse(Tokenizer& tok) {
    Params ps;
    while (tok.peek().kind == TokenKind::String) {
        Token decl = tok.next();
        std::istringstream words(decl.text);
        Param p;
        std::string extra;
        words >> p.type >> p.name >> extra;
        if (p.name.empty() || !extra.empty())
            fail(decl.loc, "expected a parameter declaration \"type name\", got \"" + clip(decl.text) + "\"");
        p.type = canonicalType(p.type);
        p.loc = decl.loc;
        const int arity = numericArity(p.type);
        const bool known =
            arity > 0 || p.type == "bool" || p.type == "string" || p.type == "texture" || p.type == "spectrum";
        if (!known) fail(decl.loc, "unknown parameter type '" + clip(p.type) + "' in \"" + clip(decl.text) + "\"");
        for (const Param& q : ps.list)
            if (q.name == p.name)
                fail(decl.loc, "parameter '" + p.name + "' given twice (first at " + q.loc.str() + ")");

        std::vector<Token> values;
        if (tok.peek().kind == TokenKind::Open) {
            Token open = tok.next();
            for (;;) {
                Token v = tok.next();
                if (v.kind == TokenKind::Close) break;
                if (v.kind == TokenKind::End)
                    fail(open.loc, "unterminated '[' of " + p.decl() + " (end of file before ']')");
                if (v.kind == TokenKind::Open) fail(v.loc, "unexpected '[' inside the values of " + p.decl());
                values.push_back(std::move(v));
            }
        } else if (tok.peek().kind == TokenKind::Word || tok.peek().kind == TokenKind::String) {
            values.push_back(tok.next());
        }
        if (values.empty()) fail(decl.loc, p.decl() + " has no value");

        if (p.type == "spectrum" && values[0].kind == TokenKind::String) {
            if (values.size() != 1) fail(values[1].loc, p.decl() + " takes one named spectrum or file");
            p.strings.push_back(values[0].text);
        } else if (arity > 0 || p.type == "spectrum") {
            for (const Token& v : values) p.numbers.push_back(parseNumber(v, p));
            const size_t n = p.numbers.size();
            if (p.type == "integer")
                for (size_t i = 0; i < n; ++i)
                    if (p.numbers[i] != std::floor(p.numbers[i]) || std::fabs(p.numbers[i]) > 2147483647.0)
                        fail(values[i].loc, p.decl() + " expects integers, got '" + clip(values[i].text) + "'");
            if (p.type == "rgb" && n != 3) fail(decl.loc, p.decl() + " needs 3 values, got " + std::to_string(n));
            if (p.type == "blackbody" && n != 1)
                fail(decl.loc, p.decl() + " needs 1 value (the temperature in kelvin), got " + std::to_string(n));
            if (p.type == "spectrum" && (n < 2 || n % 2))
                fail(decl.loc, p.decl() + " needs (wavelength, value) pairs, got " + std::to_string(n) + " numbers");
            if (arity > 1 && n % size_t(arity))
                fail(decl.loc,
                     p.decl() + " needs a multiple of " + std::to_string(arity) + " values, got " + std::to_string(n));
        } else if (p.type == "bool") {
            for (const Token& v : values) {
                if (v.text != "true" && v.text != "false")
                    fail(v.loc, p.decl() + " expects true or false, got '" + clip(v.text) + "'");
                p.strings.push_back(v.text);
            }
        } else {  // string, texture
            for (const Token& v : values) {
                if (v.kind != TokenKind::String)
                    fail(v.loc, p.decl() + " expects quoted strings, got '" + clip(v.text) + "'");
                p.strings.push_back(v.text);
            }
        }
        ps.list.push_back(std::move(p));
    }
    return ps;
}

const Param* Params::find(const std::string& name, const char* types) const {
    for (const Param& p : list) {
        if (p.name != name) continue;
        p.used = true;
        std::istringstream ts(types);
        for (std::string t; ts >> t;)
            if (t == p.type) return &p;
        fail(p.loc, "parameter '" + name + "' must be of type " + types + ", got '" + p.type + "'");
    }
    return nullptr;
}

bool Params::has(const std::string& name) const {
    for (const Param& p : list)
        if (p.name == name) return true;
    return false;
}

static const Param& single(const Param& p, size_t n) {
    if (p.numbers.size() + p.strings.size() != n)
        fail(p.loc, p.decl() + " needs " + std::to_string(n) + " value(s), got " +
                        std::to_string(p.numbers.size() + p.strings.size()));
    return p;
}

float Params::getFloat(const std::string& name, float def) const {
    const Param* p = find(name, "float");
    return p ? single(*p, 1).floats[0] : def;
}

int Params::getInt(const std::string& name, int def) const {
    const Param* p = find(name, "integer");
    return p ? int(single(*p, 1).numbers[0]) : def;
}

bool Params::getBool(const std::string& name, bool def) const {
    const Param* p = find(name, "bool");
    return p ? single(*p, 1).strings[0] == "true" : def;
}

std::string Params::getString(const std::string& name, const std::string& def) const {
    const Param* p = find(name, "string");
    return p ? single(*p, 1).strings[0] : def;
}

std::optional<Vec3> Params::getPoint3(const std::string& name) const {
    const Param* p = find(name, "point3");
    if (!p) return std::nullopt;
    single(*p, 3);
    return Vec3(p->floats[0], p->floats[1], p->floats[2]);
}

std::vector<float> Params::getFloats(const std::string& name) const {
    std::vector<float> out;
    if (const Param* p = find(name, "float")) out = p->floats;
    return out;
}

std::vector<int> Params::getInts(const std::string& name) const {
    std::vector<int> out;
    if (const Param* p = find(name, "integer"))
        for (double d : p->numbers) out.push_back(int(d));
    return out;
}

std::vector<Vec3> Params::getVec3s(const std::string& name, const char* types) const {
    std::vector<Vec3> out;
    if (const Param* p = find(name, types))
        for (size_t i = 0; i + 2 < p->floats.size(); i += 3)
            out.emplace_back(p->floats[i], p->floats[i + 1], p->floats[i + 2]);
    return out;
}

std::vector<Vec2> Params::getPoint2s(const std::string& name) const {
    std::vector<Vec2> out;
    const Param* p = find(name, "point2 float");
    if (!p) return out;
    if (p->type == "float") {  // pbrt-v3's "float uv": accepted when it pairs up
        if (p->numbers.size() % 2) fail(p->loc, p->decl() + " needs an even number of values");
        warnAt(p->loc, p->decl() + " is pbrt-v3 syntax; pbrt-v4 spells it \"point2 " + name + "\"");
    }
    for (size_t i = 0; i + 1 < p->floats.size(); i += 2) out.emplace_back(p->floats[i], p->floats[i + 1]);
    return out;
}

}  // namespace rl::pbrt
