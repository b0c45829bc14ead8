// libFuzzer target: the EPL front end and compiler (cep/epl.hpp, cep/stage.hpp). Whatever the text,
// parse_epl returns a query or throws EplError pointing inside the text; a query that parses is compiled
// on a stage, which accepts it or throws EplError, and an accepted one runs a tick of events. Any other
// exception, a crash, a leak or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "swarmgrid/cep/stage.hpp"

using namespace swarmgrid::cep;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Query q;
  try {
    q = parse_epl(text, "fuzz.epl");
  } catch (const EplError& e) {
    if (e.pos().offset > size) __builtin_trap();
    return 0;
  }
  CepStage stage(StageConfig{{6, 6, 6}, 50, 64});
  try {
    stage.add_query(std::move(q), [](const MatchBatch& b) {
      for (const Match& m : b.matches()) {
        for (std::size_t c = 0; c < b.query().select.size(); ++c) (void)b.value(m, c);
      }
    });
  } catch (const EplError&) {
    return 0;  // parsed, refused by the compiler
  }
  for (Tick t = 0; t < 3; ++t) {
    const Event events[] = {Event::of(DroneLocEvent{0, 1, 1, 1, 0}, t), Event::of(DroneLocEvent{1, 2, 1, 1, 0}, t),
                            Event::of(SObsEvent{0, 1, 2, 1}, t), Event::of(MObsEvent{0, 3, 3, 3, 0}, t)};
    stage.process_tick(t, events);
  }
  return 0;
}
