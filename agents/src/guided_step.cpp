// The guided step (navigator.hpp, GUIDED): distance to go on the known map, and giving way drone to drone.
#include <algorithm>
#include <array>

#include "swarmgrid/agents/navigator.hpp"

namespace swarmgrid::agents {

namespace {

struct Candidate {
  Cell cell;
  lockgrid::CellIndex index = 0;
  std::uint32_t to_go = 0;
  bool ahead = false;  // straight on along the way of the drone that asked this one to move
  std::uint8_t face = 0;  // kFaceSteps[face] leads here from the drone's cell
  std::uint64_t tie = 0;
};

// kFaceSteps pairs each direction with its opposite: +x, -x, +y, -y, +z, -z.
constexpr std::uint8_t opposite(std::uint8_t face) noexcept { return face ^ 1u; }

}  // namespace

Navigator::Obstruction Navigator::obstruction(const DroneState& d, const Cell& c, const cep::HazardSnapshot* hazards) const {
  if (!params_.use_hazards || hazards == nullptr) return Obstruction::none;
  const cep::CellXYZ cell{c.x, c.y, c.z};
  Obstruction found = Obstruction::none;
  for (const cep::Hazard& h : hazards->for_drone(d.name)) {
    if (h.cell != cell) continue;
    const bool drone = h.kind == cep::HazardKind::drone_current || h.kind == cep::HazardKind::drone_next;
    if (drone && params_.use_locks) continue;  // the lock table decides, and names the holder
    if (h.kind == cep::HazardKind::moving_obstacle || h.kind == cep::HazardKind::moving_reach) {
      found = Obstruction::bird;
    } else {
      return Obstruction::other;
    }
  }
  return found;
}

std::uint32_t Navigator::priority_of(const DroneState& d, std::uint32_t here, std::uint64_t tick) noexcept {
  if (here == 0) return 0;
  // The tick its leg began, earlier first (19 bits, saturating), then 12 bits of the key: at least 1 << 12,
  // above every drone at its destination. A leg's start does not change from tick to tick, so a request
  // relayed a tick late along a chain still compares as it did when made.
  const std::uint64_t started = tick - std::min<std::uint64_t>(d.leg_ticks, tick);
  const std::uint32_t rank = (1u << 19) - static_cast<std::uint32_t>(std::min<std::uint64_t>(started, (1u << 19) - 1));
  return rank << 12 | static_cast<std::uint32_t>(d.key & 0xFFF);
}

StepResult Navigator::guided_step(DroneState& d, const cep::HazardSnapshot* hazards, std::uint64_t tick, lockgrid::HeldTally& tally,
                                  bool threatened) {
  GiveWay* const way = guidance_->give_way;
  const auto t = static_cast<std::uint32_t>(tick);
  const std::uint32_t here = to_go(d, d.position);
  std::uint32_t priority = priority_of(d, here, tick);
  ++d.leg_ticks;
  // A request that outranks the drone: it inherits the request's priority and must leave its cell, for
  // as long as it remembers the request (GiveWay::kYieldTicks) or until it has moved.
  bool asked = false;
  std::uint8_t asker = 0;
  if (way != nullptr) {
    GiveWay::Yielding& yielding = way->yielding(d.id);
    if (const auto request = way->take(d.id, t); request && request->priority > priority &&
                                                 (!yielding.active || t > yielding.until || request->priority >= yielding.request.priority)) {
      yielding = {*request, t + GiveWay::kYieldTicks - 1, true};
    }
    if (yielding.active && (t > yielding.until || yielding.request.priority <= priority)) yielding.active = false;
    if (yielding.active) {
      priority = yielding.request.priority;
      asker = yielding.request.face;
      asked = true;
    }
    way->publish(d.id, priority);
  }
  if (d.position == d.destination && !threatened && !asked) {
    d.mode = Mode::arrived;
    return {Action::arrived, Reason::none};
  }
  if (d.mode == Mode::arrived) d.mode = Mode::flying;
  Draws draws(d.key, tick);
  if (d.mode == Mode::backtracking && !threatened && !asked) return backtrack_step(d, hazards, draws, tally);

  // The face neighbours not known to be blocked, nearest to go first; a drone giving way takes the cell
  // straight on along its asker's way last among equals; then at random.
  std::array<Candidate, 6> c{};
  std::size_t n = 0;
  for (std::uint8_t face = 0; face < lockgrid::kFaceSteps.size(); ++face) {
    const Cell& step = lockgrid::kFaceSteps[face];
    const Cell cell{d.position.x + step.x, d.position.y + step.y, d.position.z + step.z};
    if (!locks_.shape().contains(cell)) continue;
    const lockgrid::CellIndex index = locks_.shape().index_of(cell);
    if (guidance_->known->blocked(index)) continue;
    c[n++] = {cell, index, to_go(d, cell), asked && face == opposite(asker), face, draws()};
  }
  const auto before = [](const Candidate& a, const Candidate& b) {
    if (a.to_go != b.to_go) return a.to_go < b.to_go;
    if (a.ahead != b.ahead) return b.ahead;
    return a.tie < b.tie;
  };
  for (std::size_t k = 1; k < n; ++k) {  // insertion sort: at most six
    for (std::size_t j = k; j > 0 && before(c[j], c[j - 1]); --j) std::swap(c[j], c[j - 1]);
  }
  // Tries one cell: its obstacle hazards (rules 2 and 3), then the CAS, which also says which drone holds
  // it (rule 1's hazards are the cells other drones hold or will: the lock table refuses them too, and
  // names the holder to ask). The first holder met that ranks below the drone is the one to push (the
  // asker of a drone giving way ranks as high as the priority it inherited, so it is never pushed back).
  constexpr DroneId kNone = lockgrid::kMaxDrones;  // no drone has this id
  DroneId pushable = kNone;
  std::uint8_t pushed_from = 0;
  bool bird_in_the_way = false;  // a nearer cell is a bird's or within its reach: it moves on by itself  // the face of the pushed drone's cell that this drone is behind
  const auto take = [&](const Candidate& k) {
    if (const Obstruction o = obstruction(d, k.cell, hazards); o != Obstruction::none) {
      if (o == Obstruction::bird && k.to_go < here) bird_in_the_way = true;
      return false;
    }
    if (params_.use_locks) {
      const lockgrid::AcquireResult r = locks_.try_acquire(k.index, d.id, tally);
      if (!r.acquired) {
        if (pushable == kNone && way != nullptr && r.holder.is_drone() && way->priority(r.holder.drone_id()) < priority) {
          pushable = r.holder.drone_id();
          pushed_from = opposite(k.face);
        }
        return false;
      }
    }
    d.moving = true;
    d.next = k.cell;
    if (way != nullptr) way->yielding(d.id).active = false;  // it made way (or went its own)
    return true;
  };
  // 2. Nearer: the nearest free cell; failing that, the nearest holder that ranks lower is asked to move
  // (a drone giving way asks only once boxed in, below).
  std::size_t i = 0;
  for (; i < n && c[i].to_go < here; ++i) {
    if (take(c[i])) {
      if (threatened) ++d.avoidance_ticks;
      return {Action::move, threatened ? Reason::evade : Reason::greedy};
    }
  }
  if (pushable != kNone && !asked && !threatened) way->ask(pushable, priority, t, pushed_from);
  // 3. Asked or threatened: any other cell, nearest first. A drone giving way and boxed in by drones passes
  // the request on to the nearest holder that ranks below it (PIBT's chain, one drone a step).
  if (asked || threatened) {
    for (; i < n; ++i) {
      if (take(c[i])) {
        ++d.avoidance_ticks;
        return {Action::move, threatened ? Reason::evade : Reason::redirect};
      }
    }
    if (asked && pushable != kNone) way->ask(pushable, priority, t, pushed_from);
    if (threatened && evade_least_reached(d, hazards, tally)) return {Action::move, Reason::evade};
  }
  return hover(d, bird_in_the_way);
}

}  // namespace swarmgrid::agents
