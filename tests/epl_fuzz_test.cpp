// Seeded random inputs for the EPL front end (label: fuzz): random token soups built from the language's
// own vocabulary, mutations of the paper's queries, and raw bytes. Whatever the text, parse_epl either
// returns a query or throws EplError (never another exception, never a crash: this runs under ASan and
// UBSan in CI), every error's caret line points inside the text, and a query that parses either compiles on
// a stage and runs a tick, or is refused with EplError.

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "swarmgrid/cep/stage.hpp"
#include "swarmgrid/testing/seed.hpp"

namespace swarmgrid::cep {
namespace {

const std::vector<std::string> kVocabulary = {
    "select", "from", "where", "and", "or", "not", "in", "as", "A", "B", "O", ".", ",", ":", "(", ")", "[", "]",
    "=", "!=", "<>", "<", "<=", ">", ">=", "+", "-", "x", "y", "z", "time", "droneName", "obstacleName",
    "DroneLocEvent", "SObsEvent", "MObsEvent", "win", "std", "time", "unique", "sec", "msec", "min", "hour",
    "1", "2", "0", "99999999999999999999", "\n", " ", "//", "!", "@", "é"};

void check(const std::string& text, CepStage& stage, Tick& tick) {
  try {
    Query q = parse_epl(text, "fuzz.epl");
    try {
      stage.add_query(std::move(q), [](const MatchBatch& b) {
        for (const Match& m : b.matches()) {
          for (std::size_t c = 0; c < b.query().select.size(); ++c) (void)b.value(m, c);
        }
      });
    } catch (const EplError&) {
      return;  // parsed but refused by the stage (e.g. three streams): fine
    }
    const Event events[] = {Event::of(DroneLocEvent{0, 1, 1, 1, 0}, tick), Event::of(DroneLocEvent{1, 2, 1, 1, 0}, tick),
                            Event::of(SObsEvent{0, 1, 2, 1}, tick), Event::of(MObsEvent{0, 3, 3, 3, 0}, tick)};
    stage.process_tick(tick++, events);
  } catch (const EplError& e) {
    const std::string what = e.what();
    ASSERT_NE(what.find("fuzz.epl:"), std::string::npos) << what;
    ASSERT_LE(e.pos().offset, text.size()) << what;
    ASSERT_NE(what.rfind('^'), std::string::npos) << what;
  }
}

TEST(EplFuzz, AnyTextParsesOrFailsWithAPositionedError) {
  const auto seed = swarmgrid::testing::test_seed();
  SCOPED_TRACE(swarmgrid::testing::seed_note(seed));
  std::mt19937_64 rng(seed);
  CepStage stage(StageConfig{{6, 6, 6}, 50, 1024});
  Tick tick = 0;
  const std::uint64_t runs = swarmgrid::testing::scaled(20000, 500);
  for (std::uint64_t i = 0; i < runs; ++i) {
    std::string text;
    switch (i % 3) {
      case 0: {  // a token soup
        const std::size_t n = rng() % 40;
        for (std::size_t k = 0; k < n; ++k) text += kVocabulary[rng() % kVocabulary.size()] + (rng() % 2 ? " " : "");
        break;
      }
      case 1: {  // a paper query with a few tokens changed, deleted or inserted
        text = paper_query_text(static_cast<int>(rng() % 3) + 1);
        for (int edits = static_cast<int>(rng() % 4); edits >= 0; --edits) {
          const std::size_t at = rng() % (text.size() + 1);
          const std::string& token = kVocabulary[rng() % kVocabulary.size()];
          switch (rng() % 3) {
            case 0: text.insert(at, token); break;
            case 1: text.erase(at, rng() % 6); break;
            default: text.replace(at, std::min<std::size_t>(token.size(), text.size() - at), token); break;
          }
        }
        break;
      }
      default: {  // raw bytes
        const std::size_t n = rng() % 64;
        for (std::size_t k = 0; k < n; ++k) text += static_cast<char>(rng() % 256);
        break;
      }
    }
    ASSERT_NO_FATAL_FAILURE(check(text, stage, tick)) << "input " << i << ":\n" << text;
  }
}

}  // namespace
}  // namespace swarmgrid::cep
