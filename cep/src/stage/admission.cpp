// Admission (stage.hpp, step 2): each drained event late, early (held back), out of range, of an unknown
// name, a duplicate, or admitted, each counted (StageCounters).
#include <algorithm>

#include "stage/stage_impl.hpp"

namespace swarmgrid::cep {

[[gnu::flatten]] void CepStage::Impl::admit(Tick t, std::span<const Event> incoming) {
  admitted.clear();
  for (std::size_t s = 0; s < kStreamTypes; ++s) stream_count[s] = 0;
  // Early events held from earlier ticks whose tick has come.
  std::vector<Event> still_pending;
  bool held_back_before = false;  // true while re-considering events held from an earlier tick
  auto consider = [&](const Event& e) __attribute__((always_inline)) {  // inlined in both loops: a call per event cost ~23 instructions
    const auto stream = static_cast<std::size_t>(e.type);
    if (e.tick < t) {
      ++counters.late;
      ++counters.rejected_of[stream];
      return;
    }
    if (e.tick > t) {
      if (still_pending.size() + 1 > config.queue_capacity) {
        ++counters.early_dropped;
        ++counters.rejected_of[stream];
      } else {
        if (!held_back_before) ++counters.early;
        still_pending.push_back(e);
      }
      return;
    }
    if (!config.zone.contains(e.x, e.y, e.z)) {
      ++counters.out_of_range;
      ++counters.rejected_of[stream];
      return;
    }
    if (e.name >= config.name_limit[stream]) {  // never registered: refused before anything is sized for it
      ++counters.unknown_names;
      ++counters.rejected_of[stream];
      return;
    }
    auto& seen = last_seen[static_cast<std::size_t>(e.type)];
    if (e.name >= seen.size()) seen.resize(std::max<std::size_t>(e.name + 1, seen.size() * 2), 0);
    Tick& mark = seen[e.name];
    // A static obstacle is reported once, ever; the others once per tick.
    const bool duplicate = e.type == StreamType::SObsEvent ? mark != 0 : mark == t + 1;
    if (duplicate) {
      ++counters.duplicates;
      ++counters.rejected_of[stream];
      return;
    }
    mark = t + 1;
    ++counters.admitted;
    ++stream_count[static_cast<std::size_t>(e.type)];
    admitted.push_back(e);
  };
  std::vector<Event> held;
  held.swap(pending);
  held_back_before = true;
  for (const Event& e : held) consider(e);
  held_back_before = false;
  for (const Event& e : incoming) {
    ++counters.drained_of[static_cast<std::size_t>(e.type)];
    consider(e);
  }
  pending.swap(still_pending);
  counters.held = pending.size();
  for (std::size_t s = 0; s < kStreamTypes; ++s) {
    counters.admitted_of[s] += stream_count[s];
    counters.held_of[s] = 0;
  }
  for (const Event& e : pending) ++counters.held_of[static_cast<std::size_t>(e.type)];
}

}  // namespace swarmgrid::cep
