// The EPL parser: the paper's queries parse as shipped, the printed listings' stray comma is refused with a
// caret under it, and every kind of bad query gets a message with line, column and caret.

#include <gtest/gtest.h>

#include <string>

#include "swarmgrid/cep/epl.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {
namespace {

// The listings exactly as the paper prints them (with the comma before `from` that Esper rejects).
constexpr const char* kPrintedListing1 =
    "select A.droneName as aName, A.x as aX, A.y as aY, A.z as aZ,\n"
    "B.droneName as bName, B.x as bX, B.y as bY, B.z as bZ, from\n"
    "DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec)\n"
    "B where A.droneName != B.droneName and A.x in [B.x-2:B.x+2]\n"
    "and A.y in [B.y-2:B.y+2] and A.z in [B.z-2:B.z+2]\n"
    "and (A.x = B.x or A.y = B.y or A.z = B.z)\n";
constexpr const char* kPrintedListing2 =
    "select A.droneName as aName, A.x as aX, A.y as aY, A.z as aZ,\n"
    "O.obstacleName as oName, O.x as oX, O.y as oY, O.z as oZ, from\n"
    "DroneLocEvent.win:time(1 sec) A, SObsEvent.win:time(1 hour) O\n"
    "where A.x in [O.x-1:O.x+1] and A.y in [O.y-1:O.y+1] and A.z in\n"
    "[O.z-1:O.z+1] and (A.x = O.x or A.y = O.y or A.z = O.z)\n";

// The caret line of a formatted error: the column of '^' (1-based).
std::size_t caret_column(const std::string& what) {
  const auto last = what.rfind('\n');
  return what.find('^', last) - last;
}

EplError parse_error(const std::string& text) {
  try {
    (void)parse_epl(text, "q.epl");
  } catch (const EplError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an EplError for:\n" << text;
  return EplError("", "", {});
}

TEST(Epl, ThePapersThreeQueriesParseAsShipped) {
  for (int listing = 1; listing <= 3; ++listing) {
    const Query q = parse_epl(paper_query_text(listing), "paper_listing" + std::to_string(listing) + ".epl");
    EXPECT_EQ(q.select.size(), 8u) << listing;
    ASSERT_EQ(q.streams.size(), 2u) << listing;
    EXPECT_GE(q.where, 0) << listing;
    EXPECT_EQ(q.streams[0].stream, StreamType::DroneLocEvent);
    EXPECT_EQ(q.streams[0].window.duration_ms, 1000);
  }
  const Query q1 = parse_epl(paper_query_text(1));
  EXPECT_EQ(q1.select[0].name, "aName");
  EXPECT_EQ(q1.select[7].name, "bZ");
  EXPECT_EQ(parse_epl(paper_query_text(2)).streams[1].window.duration_ms, 3'600'000);
  EXPECT_EQ(parse_epl(paper_query_text(3)).streams[1].stream, StreamType::MObsEvent);
}

TEST(Epl, ThePrintedListingsStrayCommaIsRefusedAtTheComma) {
  for (const char* text : {kPrintedListing1, kPrintedListing2}) {
    const EplError e = parse_error(text);
    EXPECT_EQ(e.pos().line, 2u) << e.what();
    // The comma right before "from" on line 2.
    const std::string line2 = std::string(text).substr(std::string(text).find('\n') + 1);
    const std::size_t comma = line2.find(", from");
    EXPECT_EQ(e.pos().column, comma + 1) << e.what();
    EXPECT_NE(e.message().find("','"), std::string::npos) << e.what();
    EXPECT_EQ(caret_column(e.what()), comma + 1) << e.what();
    EXPECT_NE(std::string(e.what()).find("q.epl:2:"), std::string::npos) << e.what();
  }
}

TEST(Epl, UnknownStreamIsNamedWithItsPosition) {
  const EplError e = parse_error("select A.x from DroneEvent.win:time(1 sec) A");
  EXPECT_NE(e.message().find("unknown event stream 'DroneEvent'"), std::string::npos) << e.what();
  EXPECT_EQ(e.pos().line, 1u);
  EXPECT_EQ(e.pos().column, 17u);
  EXPECT_EQ(caret_column(e.what()), 17u);
}

TEST(Epl, UnknownPropertyIsNamedWithItsStream) {
  const EplError e = parse_error("select A.x from SObsEvent.win:time(1 sec) A where A.time = 3");
  EXPECT_NE(e.message().find("SObsEvent"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("'time'"), std::string::npos) << e.what();
  EXPECT_EQ(e.pos().column, 53u) << e.what();
}

TEST(Epl, UnknownAliasIsRefused) {
  const EplError e = parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where C.x = 1");
  EXPECT_NE(e.message().find("unknown alias 'C'"), std::string::npos) << e.what();
  EXPECT_EQ(e.pos().column, 55u);
}

TEST(Epl, MixingANameWithAnIntegerIsATypeErrorAtTheOperator) {
  const std::string text =
      "select A.x from DroneLocEvent.win:time(1 sec) A, SObsEvent.win:time(1 hour) O\n"
      "where A.droneName = O.x";
  const EplError e = parse_error(text);
  EXPECT_EQ(e.pos().line, 2u);
  EXPECT_EQ(e.pos().column, 19u) << e.what();  // the '='
  EXPECT_NE(e.message().find("a name"), std::string::npos) << e.what();
  EXPECT_NE(e.message().find("an integer"), std::string::npos) << e.what();
  EXPECT_EQ(caret_column(e.what()), 19u);
}

TEST(Epl, ArithmeticOnANameIsATypeError) {
  const EplError e = parse_error("select A.droneName + 1 from DroneLocEvent.win:time(1 sec) A");
  EXPECT_NE(e.message().find("'+'"), std::string::npos) << e.what();
}

TEST(Epl, WhereMustBeACondition) {
  const EplError e = parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where A.x + 1");
  EXPECT_NE(e.message().find("condition"), std::string::npos) << e.what();
}

TEST(Epl, SyntaxErrorsPointAtTheToken) {
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where A.x in [1 2]").pos().column, 65u);  // the 2 where ":" belongs
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 fortnight) A").pos().column, 42u);
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:length(5) A").pos().column, 31u);
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 sec) A, DroneLocEvent.win:time(1 sec) A").pos().column, 80u);
  EXPECT_EQ(parse_error("select A.x A.y from DroneLocEvent.win:time(1 sec) A").pos().column, 12u);
  EXPECT_EQ(parse_error("select from DroneLocEvent.win:time(1 sec) A").pos().column, 8u);
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where A.x ! 3").pos().column, 59u);
}

TEST(Epl, KeywordsAreCaseInsensitiveAndUnitsHaveTheirEsperNames) {
  const Query q = parse_epl("SELECT A.x AS ax FROM DroneLocEvent.win:time(2 minutes) A WHERE A.x IN [1:2] AND NOT A.y = 3");
  EXPECT_EQ(q.streams[0].window.duration_ms, 120'000);
  EXPECT_EQ(parse_epl("select A.x from DroneLocEvent.win:time(500 msec) A").streams[0].window.duration_ms, 500);
  EXPECT_EQ(parse_epl("select A.x from DroneLocEvent.win:time(2 hours) A").streams[0].window.duration_ms, 7'200'000);
  const Query u = parse_epl("select A.x from DroneLocEvent.std:unique(droneName) A");
  EXPECT_EQ(u.streams[0].window.kind, WindowKind::unique);
  EXPECT_EQ(u.streams[0].window.unique_key, Property::name);
}

TEST(Epl, EveryBracketFormOfInIsParsedAsEsperDefinesIt) {
  struct Case {
    const char* range;
    bool low_inclusive, high_inclusive;
  };
  for (const Case c : {Case{"[1:5]", true, true}, Case{"(1:5)", false, false}, Case{"[1:5)", true, false},
                       Case{"(1:5]", false, true}}) {
    const Query q = parse_epl(std::string("select A.x from DroneLocEvent.win:time(1 sec) A where A.x in ") + c.range);
    const ExprNode& n = q.node(q.where);
    ASSERT_EQ(n.kind, ExprKind::in_range) << c.range;
    EXPECT_EQ(n.low_inclusive, c.low_inclusive) << c.range;
    EXPECT_EQ(n.high_inclusive, c.high_inclusive) << c.range;
    // And evaluates so: x = 1 and x = 5 are inside exactly when their bracket is inclusive.
    for (int x : {0, 1, 3, 5, 6}) {
      Event e;
      e.x = x;
      const Event* tuple[2] = {&e, nullptr};
      const bool inside = (x > 1 && x < 5) || (x == 1 && c.low_inclusive) || (x == 5 && c.high_inclusive);
      EXPECT_EQ(evaluate(q, q.where, tuple) != 0, inside) << c.range << " x=" << x;
    }
  }
}

// Esper's own spellings: 'as' before a stream's alias, fractional durations; and a range whose low bound
// exceeds its high bound, which Esper swaps (3 in [4:2] is true), each bound keeping its own bracket.
TEST(Epl, EsperSpellingsOfAliasesDurationsAndReversedRangesAreReadAsEsperReadsThem) {
  const Query q = parse_epl("select A.x from DroneLocEvent.win:time(5.5 sec) as A, MObsEvent.win:time(0.25 min) B where A.x = B.x");
  EXPECT_EQ(q.streams[0].alias, "A");
  EXPECT_EQ(q.streams[0].window.duration_ms, 5500);
  EXPECT_EQ(q.streams[1].window.duration_ms, 15000);
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1.0005 sec) A").message(),
            "the window 1.0005 sec is not a whole number of milliseconds");
  struct Case {
    const char* range;
    int x;
    bool inside;
  };
  for (const Case c : {Case{"[4:2]", 3, true}, Case{"[4:2]", 2, true}, Case{"[4:2]", 4, true}, Case{"[4:2]", 5, false},
                       Case{"[4:2)", 2, false}, Case{"[4:2)", 4, true}, Case{"(4:2]", 2, true}, Case{"(4:2]", 4, false}}) {
    const Query r = parse_epl(std::string("select A.x from DroneLocEvent.win:time(1 sec) A where A.x in ") + c.range);
    Event e;
    e.x = c.x;
    const Event* tuple[2] = {&e, nullptr};
    EXPECT_EQ(evaluate(r, r.where, tuple) != 0, c.inside) << c.x << " in " << c.range;
  }
}

// What the subset leaves out is named as such, not misread; nesting and durations are bounded.
TEST(Epl, WhatTheSubsetLeavesOutIsRefusedByNameAndHostileQueriesAreBounded) {
  EXPECT_EQ(parse_error("select irstream A.x from DroneLocEvent.win:time(1 sec) A").message(),
            "'select irstream' is not in the EPL subset (only the insert stream of matches is)");
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where A.x = 1 having A.x > 0").message(),
            "'having' is not in the EPL subset (select, from, where only)");
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:length(5) A").message(), "unknown window 'win:length' (supported: win:time, std:unique)");
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent#time(1 sec) A").message(),
            "'#' (as in '#time') is not in the EPL subset: a window is win:time(N unit) or std:unique(property)");
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(9223372036854775 hour) A").message(),
            "the window is too long (more than 2^63 - 1 ms)");
  const std::string deep = "select A.x from DroneLocEvent.win:time(1 sec) A where " + std::string(100000, '(') + "A.x = 1" + std::string(100000, ')');
  EXPECT_EQ(parse_error(deep).message(), "the expression is nested more than 64 deep");
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where " + std::string(5000, '-') + "A.x = 1").message(),
            "the expression is nested more than 64 deep");
  EXPECT_EQ(parse_error("select A.x from DroneLocEvent.win:time(1 sec) A where " + [] {
              std::string s;
              for (int i = 0; i < 5000; ++i) s += "not ";
              return s;
            }() + "A.x = 1").message(),
            "the expression is nested more than 64 deep");
}

TEST(Epl, ReadingAMissingFileNamesIt) {
  try {
    (void)parse_epl_file("/nonexistent/q.epl");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/q.epl"), std::string::npos);
  }
}

}  // namespace
}  // namespace swarmgrid::cep
