#pragma once
// The subset of Esper's EPL that the paper's queries use, parsed and type-checked into a Query.
//
//   query      := 'select' item (',' item)* 'from' stream (',' stream)* ['where' expr]
//   item       := expr ['as' IDENT]
//   stream     := STREAM '.' window ['as'] IDENT          -- the alias
//   window     := 'win' ':' 'time' '(' INT ['.' DIGITS] unit ')'   -- sliding time window, whole ms
//               | 'std' ':' 'unique' '(' IDENT ')'         -- latest event per value of a property
//   unit       := msec | millisecond(s) | sec | second(s) | min | minute(s) | hour(s)
//   expr       := or ;  or := and ('or' and)* ;  and := not ('and' not)* ;  not := 'not' not | cmp
//   cmp        := sum [('=' | '!=' | '<>' | '<' | '<=' | '>' | '>=') sum | 'in' range]
//   range      := ('[' | '(') sum ':' sum (']' | ')')      -- '[' / ']' inclusive, '(' / ')' exclusive; a low
//                                                          -- bound above the high one is swapped, as Esper
//                                                          -- does, each bound keeping its bracket
//   sum        := unary (('+' | '-') unary)* ;  unary := '-' unary | primary
//   primary    := INT | ALIAS '.' PROPERTY | '(' expr ')'
//
// Keywords are case-insensitive, as in Esper; stream, alias and property names are case-sensitive.
// Not in the subset, and refused by name: `select irstream | rstream | istream | distinct`, `having`,
// `group by`, `order by`, `output`, `limit`, `#` views, windows other than win:time and std:unique.
// Bounded: nesting (parentheses, `not`, unary `-`) at 64 deep; literals and window lengths in int64 ms.
// Types: integer (x, y, z, time, literals), name (droneName, obstacleName) and boolean. '+' and '-' take
// integers; '=' and '!=' compare two integers or two names; '<', 'in' and the others take integers;
// 'and', 'or', 'not' and the where clause take booleans; a select item may be any non-boolean value.
//
// Every error (syntax, unknown stream, alias or property, mixed types) throws EplError, whose what() is
//   <file>:<line>:<column>: error: <message>
//   <the line of text>
//        ^
// with the caret under the offending token.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "swarmgrid/cep/events.hpp"

namespace swarmgrid::cep {

struct SourcePos {
  std::uint32_t line = 1;    // 1-based
  std::uint32_t column = 1;  // 1-based, in bytes
  std::uint32_t offset = 0;  // 0-based byte offset into the text
};

class EplError : public std::runtime_error {
 public:
  EplError(const std::string& formatted, std::string message, SourcePos pos)
      : std::runtime_error(formatted), message_(std::move(message)), pos_(pos) {}
  const std::string& message() const noexcept { return message_; }
  SourcePos pos() const noexcept { return pos_; }

 private:
  std::string message_;
  SourcePos pos_;
};

// Expression tree, stored flat: nodes refer to their children by index into Query::nodes.
enum class ExprKind : std::uint8_t {
  integer,   // value
  property,  // alias (index into Query::streams), property
  negate,    // -a
  add,       // a + b
  subtract,  // a - b
  equal,
  not_equal,
  less,
  less_equal,
  greater,
  greater_equal,
  in_range,  // a in [b : c]: children a, b, c; low_inclusive / high_inclusive from the brackets
  logical_and,
  logical_or,
  logical_not,
};

struct ExprNode {
  ExprKind kind = ExprKind::integer;
  ValueType type = ValueType::integer;
  std::int64_t value = 0;         // integer
  std::uint8_t alias = 0;         // property
  Property property = Property::x;
  bool low_inclusive = true;      // in_range
  bool high_inclusive = true;     // in_range
  std::int32_t a = -1, b = -1, c = -1;  // children
  SourcePos pos;                  // the token that names the node (the operator, for operators)
};

enum class WindowKind : std::uint8_t { time, unique };

struct WindowSpec {
  WindowKind kind = WindowKind::time;
  std::int64_t duration_ms = 0;   // time
  Property unique_key = Property::name;  // unique
  friend bool operator==(const WindowSpec&, const WindowSpec&) = default;
};

struct StreamItem {
  StreamType stream = StreamType::DroneLocEvent;
  WindowSpec window;
  std::string alias;
  SourcePos pos;
};

struct SelectItem {
  std::int32_t expr = -1;
  std::string name;  // the `as` alias, or the expression's text
};

struct Query {
  std::string file;                 // for messages
  std::string text;
  std::vector<SelectItem> select;
  std::vector<StreamItem> streams;  // the from list; aliases are indices into it
  std::int32_t where = -1;          // -1: no where clause
  std::vector<ExprNode> nodes;

  const ExprNode& node(std::int32_t i) const { return nodes[static_cast<std::size_t>(i)]; }
  // An EplError at `pos` in this query's text.
  [[noreturn]] void fail(SourcePos pos, const std::string& message) const;
};

// Parses and type-checks `text`. `file` names the source in error messages.
Query parse_epl(std::string_view text, std::string_view file = "<query>");

// Reads and parses a .epl file; a file that cannot be read throws std::runtime_error naming it.
Query parse_epl_file(const std::string& path);

// The formatted message for an error at `pos` of `text` (used by EplError and by the compiler).
std::string format_epl_error(std::string_view file, std::string_view text, SourcePos pos, std::string_view message);

// Evaluates node `i` of `q` on a tuple of events, one per stream item (nullptr for an empty position).
std::int64_t evaluate(const Query& q, std::int32_t i, const Event* const* tuple) noexcept;

}  // namespace swarmgrid::cep
