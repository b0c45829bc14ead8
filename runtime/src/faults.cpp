// Injected faults (faults.hpp).
#include "swarmgrid/runtime/faults.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "swarmgrid/agents/draws.hpp"

namespace swarmgrid::runtime {

namespace {

constexpr std::array<std::string_view, kFaultKinds> kNames = {"drop-loc", "delay-loc", "dup-loc",  "reorder", "drop-sobs",
                                                              "drop-mobs", "noise",    "stall",    "fail",    "slow-worker"};

std::string all_names() {
  std::string s;
  for (const std::string_view n : kNames) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

// An event's entity: its stream and its name.
std::uint64_t entity_of(const cep::Event& e) noexcept { return (std::uint64_t{static_cast<std::uint8_t>(e.type)} << 32) | e.name; }

}  // namespace

std::string_view fault_name(Fault f) noexcept { return kNames[static_cast<std::size_t>(f)]; }

bool FaultPlan::any() const noexcept {
  for (const double r : rate) {
    if (r > 0) return true;
  }
  return false;
}

FaultPlan FaultPlan::parse(std::string_view spec) {
  FaultPlan plan;
  std::array<bool, kFaultKinds> seen{};
  while (!spec.empty()) {
    const std::size_t comma = spec.find(',');
    const std::string_view item = spec.substr(0, comma);
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) throw std::invalid_argument("'" + std::string(item) + "' is not KIND=RATE");
    const std::string_view kind = item.substr(0, eq), value = item.substr(eq + 1);
    std::size_t k = 0;
    while (k < kFaultKinds && kNames[k] != kind) ++k;
    if (k == kFaultKinds) throw std::invalid_argument("unknown fault '" + std::string(kind) + "' (one of " + all_names() + ")");
    if (seen[k]) throw std::invalid_argument("'" + std::string(kind) + "' given twice");
    seen[k] = true;
    double r = 0;
    const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), r);
    if (ec != std::errc{} || end != value.data() + value.size() || !std::isfinite(r) || r < 0 || r > 1) {
      throw std::invalid_argument(std::string(kind) + "'s rate '" + std::string(value) + "' is not a number in [0, 1]");
    }
    plan.rate[k] = r;
  }
  return plan;
}

std::string FaultPlan::spec() const {
  std::string s;
  for (std::size_t k = 0; k < kFaultKinds; ++k) {
    if (rate[k] <= 0) continue;
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, rate[k]);
    (void)ec;  // a double always fits in 32 characters
    s += (s.empty() ? "" : ",") + std::string(kNames[k]) + "=" + std::string(buf, end);
  }
  return s;
}

bool strikes(const FaultPlan& plan, Fault f, std::uint64_t seed, std::uint64_t tick, std::uint64_t entity) noexcept {
  const double r = plan[f];
  if (r <= 0) return false;
  if (r >= 1) return true;
  // The draw's top 53 bits as a double in [0, 1): exact, and uniform to 2^-53.
  const std::uint64_t h = agents::hash_words(seed, 0xFA17u + static_cast<std::uint64_t>(f), tick, entity);
  return static_cast<double>(h >> 11) * 0x1p-53 < r;
}

std::uint64_t fault_draw(Fault f, std::uint64_t seed, std::uint64_t tick, std::uint64_t entity, std::uint64_t k) noexcept {
  return agents::hash_words(seed, 0xFA17u + static_cast<std::uint64_t>(f), tick, entity, k + 1);
}

std::uint64_t FaultCounts::total() const noexcept {
  std::uint64_t n = 0;
  for (const std::uint64_t c : injected) n += c;
  return n;
}

void EventFaults::deliver(std::uint32_t tick, std::vector<cep::Event>& events) {
  out_.clear();
  for (const Held& h : held_) {
    if (h.due == tick && !h.after) out_.push_back(h.event);
  }
  const auto hit = [&](Fault f, const cep::Event& e) {
    if (!strikes(plan_, f, seed_, tick, entity_of(e))) return false;
    ++counts_[f];
    return true;
  };
  for (cep::Event e : events) {
    const bool loc = e.type == cep::StreamType::DroneLocEvent;
    if (loc && hit(Fault::drop_loc, e)) continue;
    if (e.type == cep::StreamType::SObsEvent && hit(Fault::drop_sobs, e)) continue;
    if (e.type == cep::StreamType::MObsEvent && hit(Fault::drop_mobs, e)) continue;
    if (e.type != cep::StreamType::SObsEvent && hit(Fault::noise, e)) {
      const std::uint64_t d = fault_draw(Fault::noise, seed_, tick, entity_of(e), 0);
      const std::int32_t step = (d & 1u) ? 1 : -1;
      std::int32_t& axis = (d >> 1) % 3 == 0 ? e.x : (d >> 1) % 3 == 1 ? e.y : e.z;
      axis += step;  // may leave the zone: the stage refuses it as out of range
    }
    if (loc && hit(Fault::delay_loc, e)) {
      held_.push_back({tick + 1 + static_cast<std::uint32_t>(fault_draw(Fault::delay_loc, seed_, tick, entity_of(e), 0) % 2), false, e});
      continue;
    }
    if (hit(Fault::reorder, e)) {
      held_.push_back({tick + 1, true, e});
      continue;
    }
    out_.push_back(e);
    if (loc && hit(Fault::dup_loc, e)) out_.push_back(e);
  }
  for (const Held& h : held_) {
    if (h.due == tick && h.after) out_.push_back(h.event);
  }
  std::erase_if(held_, [&](const Held& h) { return h.due <= tick; });
  events.swap(out_);
}

}  // namespace swarmgrid::runtime
