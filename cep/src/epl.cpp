#include "swarmgrid/cep/epl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <utility>

namespace swarmgrid::cep {

std::string format_epl_error(std::string_view file, std::string_view text, SourcePos pos, std::string_view message) {
  std::string out(file);
  out += ':';
  out += std::to_string(pos.line);
  out += ':';
  out += std::to_string(pos.column);
  out += ": error: ";
  out += message;
  // The offending line, and a caret under the column.
  std::size_t begin = std::min<std::size_t>(pos.offset, text.size());
  while (begin > 0 && text[begin - 1] != '\n') --begin;
  std::size_t end = begin;
  while (end < text.size() && text[end] != '\n') ++end;
  out += '\n';
  for (std::size_t i = begin; i < end; ++i) {  // control bytes (a NUL would cut what() short) shown as '?'
    const auto c = static_cast<unsigned char>(text[i]);
    out += (c < 0x20 && c != '\t') || c == 0x7f ? '?' : text[i];
  }
  out += '\n';
  for (std::size_t i = begin; i < pos.offset && i < end; ++i) out += (text[i] == '\t' ? '\t' : ' ');
  out += '^';
  return out;
}

void Query::fail(SourcePos pos, const std::string& message) const {
  throw EplError(format_epl_error(file, text, pos, message), message, pos);
}

namespace {

enum class Tok : std::uint8_t {
  end, ident, integer, comma, dot, colon, lparen, rparen, lbracket, rbracket,
  eq, ne, lt, le, gt, ge, plus, minus,
};

struct Token {
  Tok kind = Tok::end;
  std::string_view text;
  std::int64_t value = 0;
  SourcePos pos;
};

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower(x) == std::tolower(y); });
}

class Parser {
 public:
  Parser(std::string_view text, std::string_view file) {
    q_.file = std::string(file);
    q_.text = std::string(text);
    text_ = q_.text;
    lex();
  }

  Query parse() {
    expect_keyword("select");
    for (const char* kw : {"irstream", "rstream", "istream", "distinct"}) {
      if (is_keyword(peek(), kw)) fail(peek().pos, "'select " + std::string(kw) + "' is not in the EPL subset (only the insert stream of matches is)");
    }
    do {
      const Token& first = peek();
      if (first.kind == Tok::ident && iequals(first.text, "from") && !q_.select.empty()) {
        fail(previous_comma_, "unexpected ',' before 'from' (Esper does not allow a trailing comma in the select list)");
      }
      SelectItem item;
      const std::size_t start = peek().pos.offset;
      item.expr = expression();
      const std::size_t stop = previous_end_;
      if (is_keyword(peek(), "as")) {
        next();
        item.name = std::string(expect(Tok::ident, "a column name after 'as'").text);
      } else {
        item.name = std::string(text_.substr(start, stop - start));
      }
      selects_.push_back({item, q_.nodes[static_cast<std::size_t>(item.expr)].pos});
      q_.select.push_back(std::move(item));
    } while (accept_comma());
    expect_keyword("from");
    do {
      stream_item();
    } while (accept_comma());
    if (is_keyword(peek(), "where")) {
      next();
      where_pos_ = peek().pos;
      q_.where = expression();
    }
    for (const char* kw : {"having", "group", "order", "output", "limit"}) {
      if (is_keyword(peek(), kw)) fail(peek().pos, "'" + std::string(kw) + "' is not in the EPL subset (select, from, where only)");
    }
    if (peek().kind != Tok::end) fail(peek().pos, "unexpected '" + std::string(peek().text) + "' after the query");
    resolve();
    return std::move(q_);
  }

 private:
  // ---- lexer ----
  void lex() {
    std::uint32_t line = 1;
    std::size_t line_start = 0;
    std::size_t i = 0;
    auto here = [&](std::size_t at) {
      return SourcePos{line, static_cast<std::uint32_t>(at - line_start + 1), static_cast<std::uint32_t>(at)};
    };
    while (i < text_.size()) {
      const char c = text_[i];
      if (c == '\n') {
        ++line;
        line_start = ++i;
        continue;
      }
      if (std::isspace(static_cast<unsigned char>(c))) {
        ++i;
        continue;
      }
      if (c == '/' && i + 1 < text_.size() && text_[i + 1] == '/') {  // line comment
        while (i < text_.size() && text_[i] != '\n') ++i;
        continue;
      }
      Token t;
      t.pos = here(i);
      const std::size_t start = i;
      if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
        while (i < text_.size() && (std::isalnum(static_cast<unsigned char>(text_[i])) || text_[i] == '_')) ++i;
        t.kind = Tok::ident;
      } else if (std::isdigit(static_cast<unsigned char>(c))) {
        std::int64_t v = 0;
        while (i < text_.size() && std::isdigit(static_cast<unsigned char>(text_[i]))) {
          if (v > (std::numeric_limits<std::int64_t>::max() - 9) / 10) {
            throw_at(t.pos, "integer literal is too large");
          }
          v = v * 10 + (text_[i] - '0');
          ++i;
        }
        t.kind = Tok::integer;
        t.value = v;
      } else {
        auto two = [&](char second) { return i + 1 < text_.size() && text_[i + 1] == second; };
        switch (c) {
          case ',': t.kind = Tok::comma; ++i; break;
          case '.': t.kind = Tok::dot; ++i; break;
          case ':': t.kind = Tok::colon; ++i; break;
          case '(': t.kind = Tok::lparen; ++i; break;
          case ')': t.kind = Tok::rparen; ++i; break;
          case '[': t.kind = Tok::lbracket; ++i; break;
          case ']': t.kind = Tok::rbracket; ++i; break;
          case '+': t.kind = Tok::plus; ++i; break;
          case '-': t.kind = Tok::minus; ++i; break;
          case '=': t.kind = Tok::eq; ++i; break;
          case '!':
            if (!two('=')) throw_at(t.pos, "unexpected character '!' (did you mean '!='?)");
            t.kind = Tok::ne; i += 2; break;
          case '<':
            if (two('=')) { t.kind = Tok::le; i += 2; }
            else if (two('>')) { t.kind = Tok::ne; i += 2; }
            else { t.kind = Tok::lt; ++i; }
            break;
          case '>':
            if (two('=')) { t.kind = Tok::ge; i += 2; }
            else { t.kind = Tok::gt; ++i; }
            break;
          case '#': throw_at(t.pos, "'#' (as in '#time') is not in the EPL subset: a window is win:time(N unit) or std:unique(property)");
          default: {
            const auto byte = static_cast<unsigned char>(c);
            char shown[8];
            if (byte < 0x20 || byte >= 0x7f) {
              std::snprintf(shown, sizeof shown, "\\x%02X", byte);
            } else {
              shown[0] = c;
              shown[1] = '\0';
            }
            throw_at(t.pos, std::string("unexpected character '") + shown + "'");
          }
        }
      }
      t.text = text_.substr(start, i - start);
      tokens_.push_back(t);
    }
    Token end;
    end.kind = Tok::end;
    end.pos = here(text_.size());
    end.text = "end of query";
    tokens_.push_back(end);
  }

  [[noreturn]] void throw_at(SourcePos pos, const std::string& message) const { q_.fail(pos, message); }
  [[noreturn]] void fail(SourcePos pos, const std::string& message) const { throw_at(pos, message); }

  // ---- token stream ----
  const Token& peek(std::size_t ahead = 0) const { return tokens_[std::min(at_ + ahead, tokens_.size() - 1)]; }
  const Token& next() {
    const Token& t = tokens_[at_];
    if (t.kind != Tok::end) {
      ++at_;
      previous_end_ = t.pos.offset + t.text.size();
    }
    return t;
  }
  static bool is_keyword(const Token& t, std::string_view k) { return t.kind == Tok::ident && iequals(t.text, k); }
  std::string describe(const Token& t) const {
    return t.kind == Tok::end ? "the end of the query" : "'" + std::string(t.text) + "'";
  }
  const Token& expect(Tok kind, std::string_view what) {
    if (peek().kind != kind) fail(peek().pos, "expected " + std::string(what) + ", found " + describe(peek()));
    return next();
  }
  void expect_keyword(std::string_view k) {
    if (!is_keyword(peek(), k)) fail(peek().pos, "expected '" + std::string(k) + "', found " + describe(peek()));
    next();
  }
  bool accept_comma() {
    if (peek().kind != Tok::comma) return false;
    previous_comma_ = next().pos;
    return true;
  }

  // ---- from list ----
  void stream_item() {
    const Token& name = expect(Tok::ident, "an event stream name");
    StreamItem item;
    item.pos = name.pos;
    const auto stream = stream_from_name(name.text);
    if (!stream) {
      fail(name.pos, "unknown event stream '" + std::string(name.text) +
                         "' (known: DroneLocEvent, SObsEvent, MObsEvent)");
    }
    item.stream = *stream;
    expect(Tok::dot, "'.' and a window after the stream name");
    const Token& ns = expect(Tok::ident, "a window ('win:time' or 'std:unique')");
    expect(Tok::colon, "':' in the window name");
    const Token& view = expect(Tok::ident, "a window ('win:time' or 'std:unique')");
    expect(Tok::lparen, "'(' after the window name");
    if (iequals(ns.text, "win") && iequals(view.text, "time")) {
      const Token& n = expect(Tok::integer, "a window length");
      // A fraction, as Esper writes it ("5.5 sec"): the digits after the point, read as text.
      std::string_view fraction;
      if (peek().kind == Tok::dot && peek(1).kind == Tok::integer && peek(1).pos.offset == n.pos.offset + n.text.size() + 1) {
        next();
        fraction = next().text;
      }
      const Token& unit = expect(Tok::ident, "a time unit (msec, sec, min, hour)");
      struct Unit {
        std::string_view name;
        std::int64_t ms;
      };
      static constexpr Unit kUnits[] = {{"msec", 1},        {"millisecond", 1}, {"milliseconds", 1}, {"sec", 1000},
                                        {"second", 1000},   {"seconds", 1000},  {"min", 60'000},     {"minute", 60'000},
                                        {"minutes", 60'000}, {"hour", 3'600'000}, {"hours", 3'600'000}};
      std::int64_t ms_per_unit = 0;
      for (const Unit& u : kUnits) {
        if (iequals(unit.text, u.name)) ms_per_unit = u.ms;
      }
      if (ms_per_unit == 0) fail(unit.pos, "unknown time unit '" + std::string(unit.text) + "' (msec, sec, min, hour)");
      // Checked arithmetic: whole milliseconds, within 2^63 - 1 (the longest window, 292 million years).
      std::int64_t ms = 0;
      if (__builtin_mul_overflow(n.value, ms_per_unit, &ms)) fail(n.pos, "the window is too long (more than 2^63 - 1 ms)");
      std::int64_t scale = 1, frac = 0;
      for (const char digit : fraction) {
        if (__builtin_mul_overflow(scale, 10, &scale) || __builtin_mul_overflow(frac, 10, &frac)) fail(n.pos, "too many digits after the point");
        frac += digit - '0';
      }
      if (!fraction.empty()) {
        std::int64_t part = 0;
        if (__builtin_mul_overflow(frac, ms_per_unit, &part) || part % scale != 0) {
          fail(n.pos, "the window " + std::string(n.text) + "." + std::string(fraction) + " " + std::string(unit.text) + " is not a whole number of milliseconds");
        }
        if (__builtin_add_overflow(ms, part / scale, &ms)) fail(n.pos, "the window is too long (more than 2^63 - 1 ms)");
      }
      if (ms <= 0) fail(n.pos, "a time window must be longer than zero");
      item.window = {WindowKind::time, ms, Property::name};
    } else if (iequals(ns.text, "std") && iequals(view.text, "unique")) {
      const Token& key = expect(Tok::ident, "the property that keys the unique window");
      const auto prop = find_property(item.stream, key.text);
      if (!prop) {
        fail(key.pos, "stream " + std::string(stream_name(item.stream)) + " has no property '" + std::string(key.text) + "'");
      }
      item.window = {WindowKind::unique, 0, prop->property};
    } else {
      fail(ns.pos, "unknown window '" + std::string(ns.text) + ":" + std::string(view.text) +
                       "' (supported: win:time, std:unique)");
    }
    expect(Tok::rparen, "')' after the window's parameters");
    if (is_keyword(peek(), "as")) next();  // Esper's optional 'as' before the alias
    const Token& alias = expect(Tok::ident, "an alias for the stream");
    for (const auto& other : q_.streams) {
      if (other.alias == alias.text) fail(alias.pos, "alias '" + std::string(alias.text) + "' is used twice");
    }
    item.alias = std::string(alias.text);
    q_.streams.push_back(item);
  }

  // ---- expressions (built before the from list is known: properties are resolved in resolve()) ----
  std::int32_t add(ExprNode n) {
    q_.nodes.push_back(n);
    return static_cast<std::int32_t>(q_.nodes.size() - 1);
  }
  // Nesting (parentheses, 'not', unary '-') is bounded, so that a hostile query cannot exhaust the stack.
  static constexpr int kMaxDepth = 64;
  struct Nested {
    Parser& p;
    explicit Nested(Parser& parser, SourcePos pos) : p(parser) {
      if (++p.depth_ > kMaxDepth) p.fail(pos, "the expression is nested more than " + std::to_string(kMaxDepth) + " deep");
    }
    ~Nested() { --p.depth_; }
  };
  std::int32_t expression() {
    const Nested guard(*this, peek().pos);
    return disjunction();
  }
  std::int32_t disjunction() {
    std::int32_t left = conjunction();
    while (is_keyword(peek(), "or")) {
      ExprNode n;
      n.kind = ExprKind::logical_or;
      n.pos = next().pos;
      n.a = left;
      n.b = conjunction();
      left = add(n);
    }
    return left;
  }
  std::int32_t conjunction() {
    std::int32_t left = negation();
    while (is_keyword(peek(), "and")) {
      ExprNode n;
      n.kind = ExprKind::logical_and;
      n.pos = next().pos;
      n.a = left;
      n.b = negation();
      left = add(n);
    }
    return left;
  }
  std::int32_t negation() {
    if (is_keyword(peek(), "not")) {
      const Nested guard(*this, peek().pos);
      ExprNode n;
      n.kind = ExprKind::logical_not;
      n.pos = next().pos;
      n.a = negation();
      return add(n);
    }
    return comparison();
  }
  std::int32_t comparison() {
    const std::int32_t left = sum();
    const Token& t = peek();
    std::optional<ExprKind> kind;
    switch (t.kind) {
      case Tok::eq: kind = ExprKind::equal; break;
      case Tok::ne: kind = ExprKind::not_equal; break;
      case Tok::lt: kind = ExprKind::less; break;
      case Tok::le: kind = ExprKind::less_equal; break;
      case Tok::gt: kind = ExprKind::greater; break;
      case Tok::ge: kind = ExprKind::greater_equal; break;
      default: break;
    }
    if (kind) {
      ExprNode n;
      n.kind = *kind;
      n.pos = next().pos;
      n.a = left;
      n.b = sum();
      return add(n);
    }
    if (is_keyword(t, "in")) {
      ExprNode n;
      n.kind = ExprKind::in_range;
      n.pos = next().pos;
      n.a = left;
      const Token& open = peek();
      if (open.kind != Tok::lbracket && open.kind != Tok::lparen) {
        fail(open.pos, "expected '[' or '(' to open the range after 'in', found " + describe(open));
      }
      next();
      n.low_inclusive = open.kind == Tok::lbracket;
      n.b = sum();
      expect(Tok::colon, "':' between the range's bounds");
      n.c = sum();
      const Token& close = peek();
      if (close.kind != Tok::rbracket && close.kind != Tok::rparen) {
        fail(close.pos, "expected ']' or ')' to close the range, found " + describe(close));
      }
      next();
      n.high_inclusive = close.kind == Tok::rbracket;
      return add(n);
    }
    return left;
  }
  std::int32_t sum() {
    std::int32_t left = unary();
    while (peek().kind == Tok::plus || peek().kind == Tok::minus) {
      ExprNode n;
      n.kind = peek().kind == Tok::plus ? ExprKind::add : ExprKind::subtract;
      n.pos = next().pos;
      n.a = left;
      n.b = unary();
      left = add(n);
    }
    return left;
  }
  std::int32_t unary() {
    if (peek().kind == Tok::minus) {
      const Nested guard(*this, peek().pos);
      ExprNode n;
      n.kind = ExprKind::negate;
      n.pos = next().pos;
      n.a = unary();
      return add(n);
    }
    return primary();
  }
  std::int32_t primary() {
    const Token& t = peek();
    if (t.kind == Tok::integer) {
      next();
      ExprNode n;
      n.kind = ExprKind::integer;
      n.value = t.value;
      n.pos = t.pos;
      return add(n);
    }
    if (t.kind == Tok::lparen) {
      next();
      const std::int32_t inner = expression();
      expect(Tok::rparen, "')'");
      return inner;
    }
    if (t.kind == Tok::ident && !is_reserved(t.text)) {
      next();
      expect(Tok::dot, "'.' and a property after the alias '" + std::string(t.text) + "'");
      const Token& prop = expect(Tok::ident, "a property name");
      ExprNode n;
      n.kind = ExprKind::property;
      n.pos = t.pos;
      unresolved_.push_back({add(n), std::string(t.text), std::string(prop.text), prop.pos});
      return unresolved_.back().node;
    }
    fail(t.pos, "expected an expression, found " + describe(t));
  }
  static bool is_reserved(std::string_view s) {
    for (auto k : {"select", "from", "where", "and", "or", "not", "in", "as"}) {
      if (iequals(s, k)) return true;
    }
    return false;
  }

  // ---- names and types ----
  void resolve() {
    for (const auto& u : unresolved_) {
      auto it = std::find_if(q_.streams.begin(), q_.streams.end(), [&](const StreamItem& s) { return s.alias == u.alias; });
      ExprNode& n = q_.nodes[static_cast<std::size_t>(u.node)];
      if (it == q_.streams.end()) fail(n.pos, "unknown alias '" + u.alias + "' (not named in the from clause)");
      const auto info = find_property(it->stream, u.property);
      if (!info) {
        fail(u.property_pos, "stream " + std::string(stream_name(it->stream)) + " (alias " + u.alias +
                                 ") has no property '" + u.property + "'");
      }
      n.alias = static_cast<std::uint8_t>(it - q_.streams.begin());
      n.property = info->property;
      n.type = info->type;
    }
    for (const auto& [item, pos] : selects_) {
      if (type_of(item.expr) == ValueType::boolean) fail(pos, "a select item must be a value, not a condition");
    }
    if (q_.where >= 0 && type_of(q_.where) != ValueType::boolean) {
      fail(where_pos_, "the where clause must be a condition (a comparison, 'in', 'and', 'or' or 'not')");
    }
  }

  static std::string type_name(ValueType t) {
    switch (t) {
      case ValueType::integer: return "an integer";
      case ValueType::name: return "a name";
      case ValueType::boolean: return "a condition";
    }
    return "?";
  }

  // Computes and stores each node's type, failing at the operator that mixes types.
  ValueType type_of(std::int32_t i) {
    ExprNode& n = q_.nodes[static_cast<std::size_t>(i)];
    auto need = [&](std::int32_t child, ValueType want, const char* role) {
      const ValueType got = type_of(child);
      if (got != want) {
        fail(n.pos, "'" + op_text(n) + "' needs " + type_name(want) + " as its " + role + ", not " + type_name(got));
      }
    };
    switch (n.kind) {
      case ExprKind::integer: n.type = ValueType::integer; break;
      case ExprKind::property: break;  // set by resolve()
      case ExprKind::negate: need(n.a, ValueType::integer, "operand"); n.type = ValueType::integer; break;
      case ExprKind::add:
      case ExprKind::subtract:
        need(n.a, ValueType::integer, "left operand");
        need(n.b, ValueType::integer, "right operand");
        n.type = ValueType::integer;
        break;
      case ExprKind::equal:
      case ExprKind::not_equal: {
        const ValueType l = type_of(n.a);
        const ValueType r = type_of(n.b);
        if (l != r || l == ValueType::boolean) {
          fail(n.pos, "'" + op_text(n) + "' compares " + type_name(l) + " with " + type_name(r) +
                          " (both sides must be integers, or both names)");
        }
        n.type = ValueType::boolean;
        break;
      }
      case ExprKind::less:
      case ExprKind::less_equal:
      case ExprKind::greater:
      case ExprKind::greater_equal:
        need(n.a, ValueType::integer, "left operand");
        need(n.b, ValueType::integer, "right operand");
        n.type = ValueType::boolean;
        break;
      case ExprKind::in_range:
        need(n.a, ValueType::integer, "tested value");
        need(n.b, ValueType::integer, "low bound");
        need(n.c, ValueType::integer, "high bound");
        n.type = ValueType::boolean;
        break;
      case ExprKind::logical_and:
      case ExprKind::logical_or:
        need(n.a, ValueType::boolean, "left operand");
        need(n.b, ValueType::boolean, "right operand");
        n.type = ValueType::boolean;
        break;
      case ExprKind::logical_not: need(n.a, ValueType::boolean, "operand"); n.type = ValueType::boolean; break;
    }
    return n.type;
  }

  std::string op_text(const ExprNode& n) const {
    std::size_t end = n.pos.offset;
    while (end < text_.size() && !std::isspace(static_cast<unsigned char>(text_[end])) && text_[end] != '[' &&
           text_[end] != '(' && !std::isalnum(static_cast<unsigned char>(text_[end]))) {
      ++end;
    }
    if (end == n.pos.offset) {
      while (end < text_.size() && std::isalpha(static_cast<unsigned char>(text_[end]))) ++end;
    }
    return std::string(text_.substr(n.pos.offset, end - n.pos.offset));
  }

  struct Unresolved {
    std::int32_t node;
    std::string alias;
    std::string property;
    SourcePos property_pos;
  };

  Query q_;
  std::string_view text_;
  std::vector<Token> tokens_;
  std::size_t at_ = 0;
  int depth_ = 0;  // Nested's count
  std::size_t previous_end_ = 0;
  SourcePos previous_comma_;
  SourcePos where_pos_;
  std::vector<Unresolved> unresolved_;
  std::vector<std::pair<SelectItem, SourcePos>> selects_;
};

}  // namespace

Query parse_epl(std::string_view text, std::string_view file) { return Parser(text, file).parse(); }

Query parse_epl_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the query file");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_epl(s.str(), path);
}

}  // namespace swarmgrid::cep
