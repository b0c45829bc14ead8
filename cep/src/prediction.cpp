#include "swarmgrid/cep/prediction.hpp"

#include <algorithm>

namespace swarmgrid::cep {

std::span<const Hazard> HazardSnapshot::for_drone(NameId d) const noexcept {
  if (static_cast<std::size_t>(d) + 1 >= begin_.size()) return {};
  return std::span<const Hazard>(hazards_).subspan(begin_[d], begin_[d + 1] - begin_[d]);
}

bool HazardSnapshot::avoid(NameId d, const CellXYZ& cell) const noexcept {
  for (const Hazard& h : for_drone(d)) {
    if (h.cell == cell) return true;
  }
  return false;
}

PredictionSinks::PredictionSinks(CepStage& stage, const IntentSource* intents)
    : intents_(intents), current_(std::make_shared<const HazardSnapshot>()) {
  stage.add_query(parse_epl(paper_query_text(1), "paper_listing1.epl"), [this](const MatchBatch& b) { on_drones(b); });
  stage.add_query(parse_epl(paper_query_text(2), "paper_listing2.epl"), [this](const MatchBatch& b) { on_static(b); });
  stage.add_query(parse_epl(paper_query_text(3), "paper_listing3.epl"), [this](const MatchBatch& b) { on_moving(b); });
}

namespace {
CellXYZ cell_of(const Event& e) { return {e.x, e.y, e.z}; }
}  // namespace

void PredictionSinks::on_drones(const MatchBatch& b) {
  tick_ = b.tick();
  // Rule 1: the other drone's current location (and below, in publish, its desired next one). Drones and
  // birds in range are reported every tick, so a report older than this tick is a cell the entity has left
  // (or a bird that has left the zone): only pairs of this tick's reports become hazards, and the others
  // are skipped without being read (ArrivedMatches). A drone's older report near an entity is no loss:
  // every cell a drone's hazards are tested at (its own and its six neighbours') is within the queries'
  // range of where it is now, so its report of this tick meets the same entity's report of this tick (the
  // later of the two in the stage's order sees the earlier).
  for (const Match& m : b.arrived_matches(Arrived::both)) {
    pending_.push_back({m.a->name, {cell_of(*m.b), HazardKind::drone_current, m.b->name}});
  }
}

void PredictionSinks::on_static(const MatchBatch& b) {
  tick_ = b.tick();
  // Rule 2: the static obstacle's location, for the drones' reports of this tick (a static obstacle is
  // reported once, ever, so its report may be of any tick its window holds; a drone's older reports are
  // skipped as for rule 1).
  for (const Match& m : b.arrived_matches(Arrived::a)) {
    pending_.push_back({m.a->name, {cell_of(*m.b), HazardKind::static_obstacle, m.b->name}});
  }
}

void PredictionSinks::on_moving(const MatchBatch& b) {
  tick_ = b.tick();
  // Rule 3: the moving obstacle's current location (and below, every cell it can reach in one move).
  for (const Match& m : b.arrived_matches(Arrived::both)) {  // only this tick's reports, as for rule 1
    pending_.push_back({m.a->name, {cell_of(*m.b), HazardKind::moving_obstacle, m.b->name}});
  }
}

void PredictionSinks::publish() {
  // One hazard per (drone, kind, entity), in (kind, entity) order: pending holds the pairs of this tick's
  // reports and the static obstacles' single reports, and the stage admits one report per entity a tick
  // (and one ever per static obstacle), so no pair is there twice. The hazards are grouped by drone with a
  // counting sort (there are as many drones as names, and most have a few hazards), and each drone's short
  // run is sorted by (kind, entity) in place and written to the snapshot in one pass (an insertion sort: the
  // runs hold ~2-3 hazards at the paper's density; std::sort above 16).
  auto key = [](const Pending& p) { return (static_cast<std::uint64_t>(p.hazard.kind) << 32) | p.hazard.entity; };
  NameId most = 0;
  for (const Pending& p : pending_) most = std::max(most, p.drone);
  const std::size_t drones = pending_.empty() ? 0 : static_cast<std::size_t>(most) + 1;
  run_start_.assign(drones + 1, 0);
  for (const Pending& p : pending_) ++run_start_[static_cast<std::size_t>(p.drone) + 1];
  for (std::size_t d = 0; d < drones; ++d) run_start_[d + 1] += run_start_[d];
  sorted_.resize(pending_.size());
  run_fill_.assign(run_start_.begin(), run_start_.end());
  for (const Pending& p : pending_) sorted_[run_fill_[p.drone]++] = p;
  auto snapshot = std::make_shared<HazardSnapshot>();
  snapshot->tick_ = tick_;
  // The pairs per rule, and from them room for every hazard they can expand into (a drone's desired next
  // cell, a bird's six reachable cells), so that the snapshot is allocated once, at its size.
  counts_ = {};
  for (const Pending& p : pending_) {
    counts_.drone_pairs += p.hazard.kind == HazardKind::drone_current ? 1 : 0;
    counts_.static_pairs += p.hazard.kind == HazardKind::static_obstacle ? 1 : 0;
    counts_.moving_pairs += p.hazard.kind == HazardKind::moving_obstacle ? 1 : 0;
  }
  snapshot->begin_.assign(drones + 1, 0);
  snapshot->hazards_.reserve(pending_.size() + (intents_ ? counts_.drone_pairs : 0) + 6 * counts_.moving_pairs);
  pending_.clear();
  for (std::size_t d = 0; d < drones; ++d) {
    snapshot->begin_[d] = static_cast<std::uint32_t>(snapshot->hazards_.size());
    Pending* const first = sorted_.data() + run_start_[d];
    Pending* const last = sorted_.data() + run_start_[d + 1];
    if (last - first > 16) {
      std::sort(first, last, [&](const Pending& l, const Pending& r) { return key(l) < key(r); });
    } else {
      for (Pending* i = first + 1; i < last; ++i) {
        const Pending p = *i;
        Pending* j = i;
        for (; j > first && key(p) < key(j[-1]); --j) *j = j[-1];
        *j = p;
      }
    }
    for (const Pending* at = first; at < last; ++at) {
      const Pending& p = *at;
      snapshot->hazards_.push_back(p.hazard);
      switch (p.hazard.kind) {
        case HazardKind::drone_current:
          if (intents_) {
            if (auto next = intents_->desired_next(p.hazard.entity)) {
              snapshot->hazards_.push_back({*next, HazardKind::drone_next, p.hazard.entity});
            }
          }
          break;
        case HazardKind::moving_obstacle: {
          static constexpr int kSteps[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
          for (const auto& step : kSteps) {
            const CellXYZ c{p.hazard.cell.x + step[0], p.hazard.cell.y + step[1], p.hazard.cell.z + step[2]};
            snapshot->hazards_.push_back({c, HazardKind::moving_reach, p.hazard.entity});
          }
          break;
        }
        default: break;
      }
    }
  }
  snapshot->begin_[drones] = static_cast<std::uint32_t>(snapshot->hazards_.size());
  std::shared_ptr<const HazardSnapshot> published = std::move(snapshot);
  {
    std::lock_guard lock(mutex_);  // the unlock publishes the snapshot's contents to current()'s lock
    current_.swap(published);
  }
  // The previous snapshot is released here, outside the lock (its last reader may still hold it).
}

}  // namespace swarmgrid::cep
