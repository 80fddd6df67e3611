// pbrt-v4 scene text: tokens (words, numbers, quoted strings, brackets; # comments) with their
// file:line:column, and the typed parameter lists that follow a directive ("float fov" [ 45 ]).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace rl::pbrt {

struct Loc {
    std::string file;
    int line = 0, column = 0;
    std::string str() const { return file + ":" + std::to_string(line) + ":" + std::to_string(column); }
};

// Throws SceneError "file:line:column: msg".
[[noreturn]] void fail(const Loc& loc, const std::string& msg);
void warnAt(const Loc& loc, const std::string& msg);

enum class TokenKind { Word, String, Open, Close, End };

struct Token {
    TokenKind kind = TokenKind::End;
    std::string text;  // a string's contents without quotes, escapes resolved
    Loc loc;
    bool isNumber() const;
};

class Tokenizer {
 public:
    // Reads the whole file; a missing or unreadable file throws at `from` (the Include) or names the path.
    Tokenizer(const std::string& path, const Loc* from);
    Token next();
    const Token& peek();
    const std::string& path() const { return path_; }

 private:
    Token scan();
    std::string path_, text_;
    size_t pos_ = 0;
    int line_ = 1, column_ = 1;
    std::optional<Token> peeked_;
};

// One parameter: "type name" and its values (numbers, or strings / bools as text).
struct Param {
    std::string type, name;
    Loc loc;
    std::vector<double> numbers;  // exact for integers (indices); ranges and integrality are checked on these
    std::vector<float> floats;    // the same numbers rounded once from their text (strtof), as Mitsuba's reader does
    std::vector<std::string> strings;
    mutable bool used = false;
    std::string decl() const { return "'" + type + " " + name + "'"; }
};

class Params {
 public:
    // Parses the parameters following a directive (none when the next token is not a quoted string).
    static Params parse(Tokenizer& tok);

    std::vector<Param> list;

    // The parameter named `name` (marked used), or null. Its type must be one of `types` (space separated).
    const Param* find(const std::string& name, const char* types) const;
    bool has(const std::string& name) const;
    float getFloat(const std::string& name, float def) const;
    int getInt(const std::string& name, int def) const;
    bool getBool(const std::string& name, bool def) const;
    std::string getString(const std::string& name, const std::string& def) const;
    std::optional<Vec3> getPoint3(const std::string& name) const;
    std::vector<float> getFloats(const std::string& name) const;
    std::vector<int> getInts(const std::string& name) const;
    std::vector<Vec3> getVec3s(const std::string& name, const char* types) const;
    std::vector<Vec2> getPoint2s(const std::string& name) const;
};

}  // namespace rl::pbrt
