#include "swarmgrid/cep/prediction.hpp"

#include <algorithm>
#include <cstdlib>

namespace swarmgrid::cep {

std::size_t HazardList::size() const noexcept {
  std::size_t n = stored_.size();
  for (const Hazard& h : stored_) n += h.kind == HazardKind::moving_obstacle ? 6 : 0;
  return n;
}

Hazard HazardList::operator[](std::size_t i) const noexcept {
  iterator it = begin();
  while (i-- > 0) ++it;
  return *it;
}

bool HazardList::contains(const CellXYZ& cell) const noexcept {
  for (const Hazard& h : stored_) {
    if (h.cell == cell) return true;
    if (h.kind == HazardKind::moving_obstacle && std::abs(h.cell.x - cell.x) + std::abs(h.cell.y - cell.y) + std::abs(h.cell.z - cell.z) == 1) return true;
  }
  return false;
}

HazardList HazardSnapshot::for_drone(NameId d) const noexcept {
  if (static_cast<std::size_t>(d) + 1 >= begin_.size()) return {};
  return HazardList(std::span<const Hazard>(hazards_).subspan(begin_[d], begin_[d + 1] - begin_[d]));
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
  // Grouped as indices into pending (4 bytes a pair, not a 24-byte copy of it: at 10^6 drones ~3.5 M pairs).
  sorted_.resize(pending_.size());
  run_fill_.assign(run_start_.begin(), run_start_.end());
  for (std::size_t i = 0; i < pending_.size(); ++i) sorted_[run_fill_[pending_[i].drone]++] = static_cast<std::uint32_t>(i);
  auto snapshot = std::make_shared<HazardSnapshot>();
  snapshot->tick_ = tick_;
  // The pairs per rule, and from them room for every hazard they can expand into (a drone's desired next
  // cell; a bird's reach is derived as it is read, HazardList), so that the snapshot is allocated once.
  counts_ = {};
  for (const Pending& p : pending_) {
    counts_.drone_pairs += p.hazard.kind == HazardKind::drone_current ? 1 : 0;
    counts_.static_pairs += p.hazard.kind == HazardKind::static_obstacle ? 1 : 0;
    counts_.moving_pairs += p.hazard.kind == HazardKind::moving_obstacle ? 1 : 0;
  }
  snapshot->begin_.assign(drones + 1, 0);
  snapshot->hazards_.reserve(pending_.size() + (intents_ ? counts_.drone_pairs : 0));
  const auto before = [&](std::uint32_t l, std::uint32_t r) { return key(pending_[l]) < key(pending_[r]); };
  for (std::size_t d = 0; d < drones; ++d) {
    snapshot->begin_[d] = static_cast<std::uint32_t>(snapshot->hazards_.size());
    std::uint32_t* const first = sorted_.data() + run_start_[d];
    std::uint32_t* const last = sorted_.data() + run_start_[d + 1];
    if (last - first > 16) {
      std::sort(first, last, before);
    } else {
      for (std::uint32_t* i = first + 1; i < last; ++i) {
        const std::uint32_t p = *i;
        std::uint32_t* j = i;
        for (; j > first && before(p, j[-1]); --j) *j = j[-1];
        *j = p;
      }
    }
    for (const std::uint32_t* at = first; at < last; ++at) {
      const Pending& p = pending_[*at];
      snapshot->hazards_.push_back(p.hazard);
      switch (p.hazard.kind) {
        case HazardKind::drone_current:
          if (intents_) {
            if (auto next = intents_->desired_next(p.hazard.entity)) {
              snapshot->hazards_.push_back({*next, HazardKind::drone_next, p.hazard.entity});
            }
          }
          break;
        default: break;
      }
    }
  }
  snapshot->begin_[drones] = static_cast<std::uint32_t>(snapshot->hazards_.size());
  snapshot->listed_ = snapshot->hazards_.size() + 6 * counts_.moving_pairs;
  pending_.clear();
  std::shared_ptr<const HazardSnapshot> published = std::move(snapshot);
  {
    std::lock_guard lock(mutex_);  // the unlock publishes the snapshot's contents to current()'s lock
    current_.swap(published);
  }
  // The previous snapshot is released here, outside the lock (its last reader may still hold it).
}

}  // namespace swarmgrid::cep
