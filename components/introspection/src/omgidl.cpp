// OMG IDL text to DynType (see omgidl.hpp): a tokenizer and a recursive-descent parser
// for the subset that message schemas use.
#include "dockline/introspection/omgidl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace dockline::introspection {

namespace {

struct Token {
  enum Kind { Ident, Number, String, Punct, End } kind = End;
  std::string text;
  int line = 0;
};

class Parser {
 public:
  Parser(TypeSet& ts, std::string schema, const std::string& text) : ts_(ts), schema_(std::move(schema)) {
    tokenize(text);
  }

  void parse() {
    definitions("");
    if (peek().kind != Token::End) fail("unexpected '" + peek().text + "'");
  }

  const DynType* find(const std::string& full) const {
    auto it = named_.find(full);
    return it == named_.end() ? nullptr : it->second;
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw TypeError("omgidl schema '" + schema_ + "': line " + std::to_string(peek().line) + ": " + what);
  }

 private:
  // ---- tokens ----
  void tokenize(const std::string& s) {
    int line = 1;
    std::size_t i = 0;
    bool line_start = true;
    while (i < s.size()) {
      char c = s[i];
      if (c == '\n') { ++line; ++i; line_start = true; continue; }
      if (std::isspace(static_cast<unsigned char>(c))) { ++i; continue; }
      if (line_start && c == '#') {  // #include, #pragma, #ifndef ...: not for us
        while (i < s.size() && s[i] != '\n') ++i;
        continue;
      }
      line_start = false;
      if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
        while (i < s.size() && s[i] != '\n') ++i;
        continue;
      }
      if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
        i += 2;
        while (i + 1 < s.size() && !(s[i] == '*' && s[i + 1] == '/')) line += s[i++] == '\n';
        if (i + 1 >= s.size()) throw TypeError("omgidl schema '" + schema_ + "': line " + std::to_string(line) + ": unterminated comment");
        i += 2;
        continue;
      }
      Token t;
      t.line = line;
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        t.kind = Token::Ident;
        while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) t.text += s[i++];
      } else if (std::isdigit(static_cast<unsigned char>(c))) {
        t.kind = Token::Number;
        while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '.')) t.text += s[i++];
      } else if (c == '"' || c == '\'') {
        t.kind = Token::String;
        char q = s[i++];
        while (i < s.size() && s[i] != q) {
          if (s[i] == '\\' && i + 1 < s.size()) ++i;
          t.text += s[i++];
        }
        if (i >= s.size()) throw TypeError("omgidl schema '" + schema_ + "': line " + std::to_string(line) + ": unterminated string");
        ++i;
      } else if (c == ':' && i + 1 < s.size() && s[i + 1] == ':') {
        t.kind = Token::Punct;
        t.text = "::";
        i += 2;
      } else {
        t.kind = Token::Punct;
        t.text = std::string(1, c);
        ++i;
      }
      toks_.push_back(std::move(t));
    }
    Token end;
    end.line = line;
    toks_.push_back(end);
  }

  const Token& peek(std::size_t k = 0) const { return toks_[std::min(pos_ + k, toks_.size() - 1)]; }
  Token next() {
    Token t = peek();
    if (pos_ < toks_.size() - 1) ++pos_;
    return t;
  }
  bool accept(const std::string& p) {
    if (peek().kind != Token::String && peek().text == p) return next(), true;
    return false;
  }
  void expect(const std::string& p) {
    if (!accept(p)) fail("expected '" + p + "', found '" + (peek().kind == Token::End ? "end of schema" : peek().text) + "'");
  }
  std::string ident() {
    if (peek().kind != Token::Ident) fail("expected a name, found '" + peek().text + "'");
    return next().text;
  }

  // ---- annotations ----
  struct Annotations {
    std::optional<Extensibility> ext;
    bool key = false, optional = false;
    std::optional<std::int64_t> id, value;
  };

  Annotations annotations(const std::string& scope) {
    Annotations a;
    while (accept("@")) {
      std::string name = ident();
      while (accept("::")) name = ident();  // @a::b -> b
      // @id(N) and @value(N) take a constant expression, evaluated where it stands; other
      // annotations' arguments are kept as tokens.
      std::vector<Token> args;
      std::optional<std::int64_t> number;
      if (accept("(")) {
        if (name == "id" || name == "value") {
          number = expr(scope);
        } else {
          int depth = 1;
          while (true) {
            if (peek().kind == Token::End) fail("unterminated annotation @" + name);
            if (peek().text == "(") ++depth;
            if (peek().text == ")" && --depth == 0) break;
            args.push_back(next());
          }
        }
        expect(")");
      }
      if ((name == "id" || name == "value") && !number) fail("@" + name + " needs a value: @" + name + "(N)");
      if (name == "final") a.ext = Extensibility::Final;
      else if (name == "appendable") a.ext = Extensibility::Appendable;
      else if (name == "mutable") a.ext = Extensibility::Mutable;
      else if (name == "extensibility") {
        std::string v = args.empty() ? "" : args.back().text;
        if (v == "FINAL") a.ext = Extensibility::Final;
        else if (v == "APPENDABLE") a.ext = Extensibility::Appendable;
        else if (v == "MUTABLE") a.ext = Extensibility::Mutable;
        else fail("@extensibility(" + v + "): expected FINAL, APPENDABLE or MUTABLE");
      } else if (name == "key") a.key = args.empty() || args[0].text != "FALSE";
      else if (name == "optional") a.optional = args.empty() || args[0].text != "FALSE";
      else if (name == "id") a.id = number;
      else if (name == "value") a.value = number;
      // Others (@topic, @default, @unit, @verbatim, @nested ...) do not change the wire.
    }
    return a;
  }

  // ---- constant expressions (integers) ----
  std::int64_t expr(const std::string& scope) {
    std::int64_t v = term(scope);
    while (peek().text == "+" || peek().text == "-") {
      bool plus = next().text == "+";
      std::int64_t r = term(scope);
      v = plus ? v + r : v - r;
    }
    return v;
  }
  std::int64_t term(const std::string& scope) {
    std::int64_t v = factor(scope);
    while (peek().text == "*" || peek().text == "/") {
      bool mul = next().text == "*";
      std::int64_t r = factor(scope);
      if (!mul && r == 0) fail("division by zero in a constant");
      v = mul ? v * r : v / r;
    }
    return v;
  }
  std::int64_t factor(const std::string& scope) {
    if (accept("(")) {
      std::int64_t v = expr(scope);
      expect(")");
      return v;
    }
    if (accept("-")) return -factor(scope);
    if (accept("+")) return factor(scope);
    if (peek().kind == Token::Number) {
      std::string t = next().text;
      try {
        std::size_t used = 0;
        long long v = std::stoll(t, &used, 0);
        if (used != t.size()) fail("'" + t + "' is not an integer");
        return v;
      } catch (const std::logic_error&) {
        fail("'" + t + "' is not an integer");
      }
    }
    if (peek().kind == Token::Ident || peek().text == "::") {
      std::string name = scoped_name();
      auto c = lookup(constants_, name, scope);
      if (!c) fail("unknown constant '" + name + "'");
      return *c;
    }
    fail("expected a constant expression, found '" + peek().text + "'");
  }

  // ---- names ----
  std::string scoped_name() {
    std::string n;
    if (accept("::")) n = "::";
    n += ident();
    while (accept("::")) n += "::" + ident();
    return n;
  }
  // Resolves `name` from `scope` outwards ("a::b" tries a::b::N, a::N, N).
  template <class Map>
  std::optional<typename Map::mapped_type> lookup(const Map& m, const std::string& name, const std::string& scope) const {
    if (name.rfind("::", 0) == 0) {
      auto it = m.find(name.substr(2));
      if (it == m.end()) return std::nullopt;
      return it->second;
    }
    std::string s = scope;
    while (true) {
      auto it = m.find(s.empty() ? name : s + "::" + name);
      if (it != m.end()) return it->second;
      if (s.empty()) return std::nullopt;
      auto cut = s.rfind("::");
      s = cut == std::string::npos ? "" : s.substr(0, cut);
    }
  }

  // ---- types ----
  std::uint32_t bound(const std::string& scope, const char* what) {
    std::int64_t v = expr(scope);
    if (v <= 0 || v > 0x7fffffff) fail(std::string(what) + " must be positive, not " + std::to_string(v));
    return static_cast<std::uint32_t>(v);
  }

  const DynType* type_spec(const std::string& scope) {
    const std::string w = peek().kind == Token::Ident ? peek().text : "";
    if (w == "sequence") {
      next();
      expect("<");
      const DynType* e = type_spec(scope);
      std::uint32_t b = 0;
      if (accept(",")) b = bound(scope, "a sequence bound");
      expect(">");
      return ts_.sequence(e, b);
    }
    if (w == "string" || w == "wstring") {
      next();
      std::uint32_t b = 0;
      if (accept("<")) {
        b = bound(scope, "a string bound");
        expect(">");
      }
      if (w == "string") return ts_.string(b);
      DynType* t = ts_.add(TypeKind::String16);
      t->bound = b;
      return t;
    }
    if (w == "map") fail("map types are not supported");
    static const std::map<std::string, TypeKind> one = {
        {"boolean", TypeKind::Boolean}, {"octet", TypeKind::Byte},     {"char", TypeKind::Char8},
        {"wchar", TypeKind::Char16},    {"short", TypeKind::Int16},    {"float", TypeKind::Float32},
        {"double", TypeKind::Float64},  {"int8", TypeKind::Int8},      {"uint8", TypeKind::UInt8},
        {"int16", TypeKind::Int16},     {"uint16", TypeKind::UInt16},  {"int32", TypeKind::Int32},
        {"uint32", TypeKind::UInt32},   {"int64", TypeKind::Int64},    {"uint64", TypeKind::UInt64}};
    if (auto it = one.find(w); it != one.end()) {
      next();
      return ts_.primitive(it->second);
    }
    if (w == "unsigned") {
      next();
      if (accept("short")) return ts_.primitive(TypeKind::UInt16);
      expect("long");
      return ts_.primitive(accept("long") ? TypeKind::UInt64 : TypeKind::UInt32);
    }
    if (w == "long") {
      next();
      if (accept("long")) return ts_.primitive(TypeKind::Int64);
      if (accept("double")) return ts_.primitive(TypeKind::Float128);
      return ts_.primitive(TypeKind::Int32);
    }
    if (peek().kind != Token::Ident && peek().text != "::") fail("expected a type, found '" + peek().text + "'");
    std::string name = scoped_name();
    auto t = lookup(named_, name, scope);
    if (!t) fail("unknown type '" + name + "'");
    return *t;
  }

  // name[2][3] -> (name, array of the element)
  std::pair<std::string, const DynType*> declarator(const DynType* t, const std::string& scope) {
    std::string name = ident();
    std::vector<std::uint32_t> dims;
    while (accept("[")) {
      dims.push_back(bound(scope, "an array length"));
      expect("]");
    }
    if (!dims.empty()) t = ts_.array(t, dims);
    return {name, t};
  }

  // ---- definitions ----
  void definitions(const std::string& scope) {
    while (peek().kind != Token::End && peek().text != "}") {
      if (accept(";")) continue;
      Annotations a = annotations(scope);
      std::string kw = peek().kind == Token::Ident ? peek().text : "";
      if (kw == "module") {
        next();
        std::string n = ident();
        expect("{");
        definitions(join(scope, n));
        expect("}");
        accept(";");
      } else if (kw == "struct") {
        next();
        struct_def(scope, a);
      } else if (kw == "enum") {
        next();
        enum_def(scope);
      } else if (kw == "const") {
        next();
        const DynType* t = type_spec(scope);
        std::string n = ident();
        expect("=");
        if (t->kind == TypeKind::String8 || t->kind == TypeKind::Float32 || t->kind == TypeKind::Float64 ||
            t->kind == TypeKind::Boolean || t->kind == TypeKind::Char8 || t->kind == TypeKind::Enum) {
          while (peek().kind != Token::End && peek().text != ";") next();  // not usable as a bound: skipped
        } else {
          constants_[join(scope, n)] = expr(scope);
        }
        expect(";");
      } else if (kw == "typedef") {
        next();
        const DynType* t = type_spec(scope);
        do {
          auto [n, d] = declarator(t, scope);
          named_[join(scope, n)] = d;
        } while (accept(","));
        expect(";");
      } else if (kw == "union" || kw == "bitmask" || kw == "bitset") {
        fail(kw + " types are not supported");
      } else {
        fail("expected a definition (module, struct, enum, const, typedef), found '" + peek().text + "'");
      }
    }
  }

  static std::string join(const std::string& scope, const std::string& n) { return scope.empty() ? n : scope + "::" + n; }

  void struct_def(const std::string& scope, const Annotations& a) {
    std::string n = ident();
    std::string full = join(scope, n);
    if (accept(";")) return;  // a forward declaration
    DynType* t = ts_.add(TypeKind::Struct, full);
    t->extensibility = a.ext.value_or(Extensibility::Final);
    if (accept(":")) {
      std::string b = scoped_name();
      auto base = lookup(named_, b, scope);
      if (!base || (*base)->kind != TypeKind::Struct) fail("base '" + b + "' of " + full + " is not a struct");
      t->base = *base;
    }
    named_[full] = t;  // members may refer to it (through a sequence)
    expect("{");
    std::uint32_t next_id = 0;
    for (const DynType* b = t->base; b; b = b->base) next_id += static_cast<std::uint32_t>(b->members.size());
    while (!accept("}")) {
      if (peek().kind == Token::End) fail("struct " + full + " is not closed");
      Annotations ma = annotations(full);
      const DynType* mt = type_spec(full);
      do {
        auto [mn, d] = declarator(mt, full);
        DynMember m;
        m.name = mn;
        m.type = d;
        m.key = ma.key;
        m.optional = ma.optional;
        m.id = ma.id ? static_cast<std::uint32_t>(*ma.id) : next_id;
        next_id = m.id + 1;
        t->members.push_back(m);
      } while (accept(","));
      expect(";");
    }
    accept(";");
  }

  void enum_def(const std::string& scope) {
    std::string n = ident();
    std::string full = join(scope, n);
    DynType* t = ts_.add(TypeKind::Enum, full);
    expect("{");
    std::int64_t v = 0;
    do {
      Annotations a = annotations(scope);
      if (peek().text == "}") break;
      std::string lit = ident();
      if (a.value) v = *a.value;
      t->literals.push_back({lit, v});
      constants_[join(scope, lit)] = v;  // enumerators are usable as values
      ++v;
    } while (accept(","));
    expect("}");
    accept(";");
    named_[full] = t;
  }

  TypeSet& ts_;
  std::string schema_;
  std::vector<Token> toks_;
  std::size_t pos_ = 0;
  std::map<std::string, const DynType*> named_;
  std::map<std::string, std::int64_t> constants_;
};

}  // namespace

const DynType* parse_omgidl(TypeSet& ts, const std::string& root, const std::string& text) {
  Parser p(ts, root, text);
  p.parse();
  std::string name = root.rfind("::", 0) == 0 ? root.substr(2) : root;
  const DynType* t = p.find(name);
  if (!t) throw TypeError("omgidl schema '" + root + "': the schema does not define " + name);
  ts.root = t;
  return t;
}

}  // namespace dockline::introspection
