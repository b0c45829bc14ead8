// RouteFields (route_fields.hpp).
#include "swarmgrid/agents/route_fields.hpp"

namespace swarmgrid::agents {

std::uint32_t RouteFields::acquire(lockgrid::CellIndex destination) {
  if (const auto it = by_destination_.find(destination); it != by_destination_.end()) {
    ++slots_[it->second].users;
    return it->second;
  }
  const std::uint64_t size = known_.shape().cell_count() * sizeof(std::uint32_t);
  if (bytes_ + size > budget_) {
    ++counts_.refused;
    return kNoField;
  }
  std::uint32_t slot;
  if (!free_slots_.empty()) {
    slot = free_slots_.back();
    free_slots_.pop_back();
  } else {
    slot = static_cast<std::uint32_t>(slots_.size());
    slots_.emplace_back();
  }
  slots_[slot].field = std::make_unique<DistanceField>(known_, destination);
  slots_[slot].users = 1;
  ++counts_.built;
  by_destination_.emplace(destination, slot);
  bytes_ += size;
  return slot;
}

void RouteFields::release(std::uint32_t slot) {
  if (slot == kNoField || slot >= slots_.size() || slots_[slot].users == 0) return;
  if (--slots_[slot].users > 0) return;
  by_destination_.erase(slots_[slot].field->destination());
  slots_[slot].field.reset();
  bytes_ -= known_.shape().cell_count() * sizeof(std::uint32_t);
  free_slots_.push_back(slot);
}

void RouteFields::prepare(std::span<const lockgrid::CellIndex> newly_blocked) {
  newly_.assign(newly_blocked.begin(), newly_blocked.end());
  counts_.obstacles += newly_.size();
}

void RouteFields::update_one(std::size_t i) {
  Slot& s = slots_[i];
  s.changed = 0;
  if (s.field && !newly_.empty()) s.changed = s.field->block(known_, newly_);
}

void RouteFields::finish() {
  for (const Slot& s : slots_) counts_.repaired_cells += s.changed;
  newly_.clear();
}

}  // namespace swarmgrid::agents
