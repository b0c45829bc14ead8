#include "swarmgrid/cep/reference.hpp"

#include <algorithm>
#include <tuple>

namespace swarmgrid::cep {

ReferenceEvaluator::ReferenceEvaluator(const StageConfig& config, Query query)
    : config_(config), query_(std::move(query)), windows_(query_.streams.size()), seen_(kStreamTypes) {}

void ReferenceEvaluator::prime(Tick t, std::span<const Event> events) {
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    const WindowSpec& w = query_.streams[i].window;
    if (w.kind == WindowKind::time) {
      const std::int64_t ticks = (w.duration_ms + config_.tick_ms - 1) / config_.tick_ms;
      std::erase_if(windows_[i], [&](const Entry& en) { return static_cast<std::int64_t>(en.event.tick) + ticks <= t; });
    }
    for (const Event& e : events) {
      if (query_.streams[i].stream != e.type || e.tick != t) continue;
      if (w.kind == WindowKind::unique) {
        const std::int64_t key = property_value(e, w.unique_key);
        std::erase_if(windows_[i], [&](const Entry& en) { return property_value(en.event, w.unique_key) == key; });
      }
      windows_[i].push_back({e, next_uid_++});
    }
  }
  for (const Event& e : events) {
    auto& seen = seen_[static_cast<std::size_t>(e.type)];
    if (seen.size() <= e.name) seen.resize(e.name + 1, 0);
    seen[e.name] = t + 1;
  }
}

std::vector<ReferenceMatch> ReferenceEvaluator::process_tick(Tick t, std::span<const Event> events) {
  // Admission: late dropped, early held, out of range dropped, duplicates dropped (first kept).
  std::vector<Event> candidates;
  std::vector<Event> still_held;
  for (const Event& e : held_) (e.tick == t ? candidates : still_held).push_back(e);
  for (const Event& e : events) {
    if (e.tick > t) {
      still_held.push_back(e);
    } else if (e.tick == t) {
      candidates.push_back(e);
    }
  }
  held_ = std::move(still_held);
  std::vector<Event> admitted;
  for (const Event& e : candidates) {
    if (!config_.zone.contains(e.x, e.y, e.z)) continue;
    auto& seen = seen_[static_cast<std::size_t>(e.type)];
    if (seen.size() <= e.name) seen.resize(e.name + 1, 0);
    if (e.type == StreamType::SObsEvent ? seen[e.name] != 0 : seen[e.name] == t + 1) continue;
    seen[e.name] = t + 1;
    admitted.push_back(e);
  }
  // Order: stream (SObsEvent, MObsEvent, DroneLocEvent), then 4x4x4 block of the zone (from the zone's
  // corner) in the stage's bands: the band of its row of blocks (rows counted from 1, the stage's padding
  // row being 0; band_rows_of(config) rows a band), then z, y, x; then cell in the block (z, y, x), then
  // name: the stage's rule (stage.hpp).
  auto rank = [](StreamType s) { return s == StreamType::SObsEvent ? 0 : s == StreamType::MObsEvent ? 1 : 2; };
  const std::uint64_t band_rows = std::max<std::size_t>(band_rows_of(config_), 1);
  auto order_key = [&](const Event& e) {
    const std::int32_t x = e.x - config_.zone.x0, y = e.y - config_.zone.y0, z = e.z - config_.zone.z0;
    return std::make_tuple(rank(e.type), static_cast<std::uint64_t>(y / 4 + 1) / band_rows, z / 4, y / 4, x / 4, z % 4, y % 4, x % 4, e.name);
  };
  std::stable_sort(admitted.begin(), admitted.end(), [&](const Event& a, const Event& b) { return order_key(a) < order_key(b); });
  // Expiry before the tick's arrivals.
  for (std::size_t i = 0; i < windows_.size(); ++i) {
    const WindowSpec& w = query_.streams[i].window;
    if (w.kind != WindowKind::time) continue;
    const std::int64_t ticks = (w.duration_ms + config_.tick_ms - 1) / config_.tick_ms;
    std::erase_if(windows_[i], [&](const Entry& en) { return static_cast<std::int64_t>(en.event.tick) + ticks <= t; });
  }
  std::vector<ReferenceMatch> out;
  for (const Event& e : admitted) {
    const std::uint64_t uid = next_uid_++;
    for (std::size_t i = 0; i < windows_.size(); ++i) {
      if (query_.streams[i].stream != e.type) continue;
      const WindowSpec& w = query_.streams[i].window;
      if (w.kind == WindowKind::unique) {
        const std::int64_t key = property_value(e, w.unique_key);
        std::erase_if(windows_[i], [&](const Entry& en) { return property_value(en.event, w.unique_key) == key; });
      }
      windows_[i].push_back({e, uid});
    }
    if (query_.streams.size() == 1) {
      if (query_.streams[0].stream != e.type) continue;
      const Event* tuple[2] = {&e, nullptr};
      if (query_.where < 0 || evaluate(query_, query_.where, tuple)) out.push_back({e, Event{}, false});
      continue;
    }
    for (std::size_t pos = 0; pos < 2; ++pos) {
      if (query_.streams[pos].stream != e.type) continue;
      const bool self_join_second = pos == 1 && query_.streams[0].stream == query_.streams[1].stream;
      for (const Entry& other : windows_[1 - pos]) {
        if (self_join_second && other.uid == uid) continue;  // (e, e) was already tested in position 0
        const Event* tuple[2] = {pos == 0 ? &e : &other.event, pos == 0 ? &other.event : &e};
        if (query_.where < 0 || evaluate(query_, query_.where, tuple)) out.push_back({*tuple[0], *tuple[1], true});
      }
    }
  }
  return out;
}

}  // namespace swarmgrid::cep
