#include "swarmgrid/agents/navigator.hpp"

#include <algorithm>
#include <array>
#include <cstdlib>

namespace swarmgrid::agents {

std::uint32_t manhattan(const Cell& a, const Cell& b) noexcept {
  return static_cast<std::uint32_t>(std::abs(a.x - b.x) + std::abs(a.y - b.y) + std::abs(a.z - b.z));
}

namespace {

cep::CellXYZ to_cep(const Cell& c) { return {c.x, c.y, c.z}; }

std::int32_t component(const Cell& c, int axis) { return axis == 0 ? c.x : axis == 1 ? c.y : c.z; }

Cell moved(const Cell& c, int axis, int dir) {
  Cell n = c;
  (axis == 0 ? n.x : axis == 1 ? n.y : n.z) += dir;
  return n;
}

template <std::size_t N>
void shuffle_first(std::array<Cell, N>& cells, std::size_t n, Draws& draws) {
  for (std::size_t i = n; i > 1; --i) std::swap(cells[i - 1], cells[draws.below(i)]);
}

}  // namespace

std::uint32_t Navigator::to_go(const DroneState& d, const Cell& c) const noexcept {
  if (guidance_ != nullptr) {
    // A cell the known obstacles cut off from the destination is kUnreachable: never nearer.
    if (const DistanceField* f = guidance_->fields->field(d.field)) return f->at(locks_.shape().index_of(c));
  }
  return manhattan(c, d.destination);
}

bool Navigator::take_off(DroneState& d, lockgrid::HeldTally& tally) {
  d.best_distance = to_go(d, d.position);
  if (d.position == d.destination) d.mode = Mode::arrived;
  if (!params_.use_locks) return true;
  return locks_.try_acquire(locks_.shape().index_of(d.position), d.id, tally).acquired;
}

void Navigator::retarget(DroneState& d, const Cell& destination) const {
  d.destination = destination;
  if (d.mode == Mode::crashed) return;
  d.mode = d.position == destination ? Mode::arrived : Mode::flying;
  d.best_distance = to_go(d, d.position);
  d.leg_ticks = 0;
  d.hover_run = 0;
  d.since_progress = 0;
  d.backtrack_done = 0;
  d.backtrack_tries = 0;
}

bool Navigator::allowed(const DroneState& d, const Cell& c, const cep::HazardSnapshot* hazards) const {
  if (!locks_.shape().contains(c)) return false;
  return !(params_.use_hazards && hazards != nullptr && hazards->avoid(d.name, to_cep(c)));  // rules 1-3
}

bool Navigator::try_move(DroneState& d, const Cell& c, const cep::HazardSnapshot* hazards, lockgrid::HeldTally& tally) {
  if (!allowed(d, c, hazards)) return false;
  // The CAS: fails at once if another drone holds c (its current or next cell) or c is a known obstacle.
  if (params_.use_locks && !locks_.try_acquire(locks_.shape().index_of(c), d.id, tally).acquired) return false;
  d.moving = true;
  d.next = c;
  return true;
}

void Navigator::mark_known_obstacles(const DroneState& d, const cep::HazardSnapshot* hazards, lockgrid::HeldTally& tally) {
  if (!params_.use_locks || !params_.use_hazards || hazards == nullptr) return;
  // A detected static obstacle becomes a permanent holder of its cell (never from ground truth).
  for (const cep::Hazard& h : hazards->for_drone(d.name)) {
    if (h.kind == cep::HazardKind::static_obstacle && locks_.shape().contains(Cell{h.cell.x, h.cell.y, h.cell.z})) {
      (void)locks_.mark_static_obstacle(locks_.shape().index_of(Cell{h.cell.x, h.cell.y, h.cell.z}), tally);
    }
  }
}

StepResult Navigator::step(DroneState& d, const cep::HazardSnapshot* hazards, std::uint64_t tick, lockgrid::HeldTally& tally) {
  if (d.mode == Mode::crashed) return {Action::arrived, Reason::none};
  mark_known_obstacles(d, hazards, tally);
  if (!moves_at(d.key, d.move_every, tick)) return {d.position == d.destination ? Action::arrived : Action::hover, Reason::resting};

  // 1. Evade a moving obstacle that can enter this cell next.
  bool threatened = false;
  if (params_.evade_moving && params_.use_hazards && hazards != nullptr) {
    for (const cep::Hazard& h : hazards->for_drone(d.name)) {
      if ((h.kind == cep::HazardKind::moving_reach || h.kind == cep::HazardKind::moving_obstacle) &&
          h.cell == to_cep(d.position)) {
        threatened = true;
      }
    }
  }
  if (guidance_ != nullptr) return guided_step(d, hazards, tick, tally, threatened);  // GUIDED (navigator.hpp)
  // 0. At the destination the drone stays, unless a bird can enter its cell: then it gets out of the way
  // and comes back (birds ignore drones; waiting there would be a collision).
  if (d.position == d.destination && !threatened) {
    d.mode = Mode::arrived;
    return {Action::arrived, Reason::none};
  }
  if (d.mode == Mode::arrived) d.mode = Mode::flying;
  Draws draws(d.key, tick);
  if (d.mode == Mode::backtracking && !threatened) return backtrack_step(d, hazards, draws, tally);

  // 2. Greedy: the axes that reduce the distance, in random order.
  std::array<Cell, 6> greedy{};
  std::array<Cell, 6> other{};
  std::size_t n_greedy = 0, n_other = 0;
  for (int axis = 0; axis < 3; ++axis) {
    const std::int32_t delta = component(d.destination, axis) - component(d.position, axis);
    if (delta != 0) {
      greedy[n_greedy++] = moved(d.position, axis, delta > 0 ? 1 : -1);
      if (threatened) other[n_other++] = moved(d.position, axis, delta > 0 ? -1 : 1);  // away, only to evade
    } else {
      other[n_other++] = moved(d.position, axis, 1);  // sideways: the redirect candidates
      other[n_other++] = moved(d.position, axis, -1);
    }
  }
  shuffle_first(greedy, n_greedy, draws);
  shuffle_first(other, n_other, draws);
  for (std::size_t i = 0; i < n_greedy; ++i) {
    if (try_move(d, greedy[i], hazards, tally)) {
      if (threatened) ++d.avoidance_ticks;
      return {Action::move, threatened ? Reason::evade : Reason::greedy};
    }
  }
  // 3. Redirect: another direction.
  for (std::size_t i = 0; i < n_other; ++i) {
    if (try_move(d, other[i], hazards, tally)) {
      ++d.avoidance_ticks;
      return {Action::move, threatened ? Reason::evade : Reason::redirect};
    }
  }
  // 1b. Still threatened and every way out is within some bird's reach.
  if (threatened && evade_least_reached(d, hazards, tally)) return {Action::move, Reason::evade};
  return hover(d, false);
}

StepResult Navigator::hover(DroneState& d, bool bird_in_the_way) {
  // 4. Hover; 5. backtrack when hovering too long. Guided, after its own patience, counting the ticks it
  // waits for drones (those it asked to move included, so that two drones that ask each other in vain, as
  // in a swap in a dead end, part at last) but not those it waits for a bird to pass on its way: the bird
  // moves on by itself, and the way is still the shortest.
  ++d.hovers;
  ++d.avoidance_ticks;
  if (!(guidance_ != nullptr && bird_in_the_way)) ++d.hover_run;
  const std::uint32_t patience = guidance_ != nullptr ? params_.guided_hover_patience : params_.hover_patience;
  if (d.hover_run >= patience && params_.backtrack_steps > 0) {
    d.mode = Mode::backtracking;
    ++d.backtrack_episodes;
    d.backtrack_done = 0;
    d.backtrack_tries = 0;
    d.hover_run = 0;
  }
  return {Action::hover, Reason::none};
}

// Every way out is within some bird's reach: take the way out that the fewest birds can reach (never a
// bird's, a drone's or an obstacle's cell), if it is safer than staying.
bool Navigator::evade_least_reached(DroneState& d, const cep::HazardSnapshot* hazards, lockgrid::HeldTally& tally) {
  auto birds_reaching = [&](const Cell& c) {
    std::uint32_t n = 0;
    for (const cep::Hazard& h : hazards->for_drone(d.name)) {
      if (h.cell == to_cep(c) && h.kind == cep::HazardKind::moving_reach) ++n;
    }
    return n;
  };
  auto blocked_otherwise = [&](const Cell& c) {
    for (const cep::Hazard& h : hazards->for_drone(d.name)) {
      if (h.cell == to_cep(c) && h.kind != cep::HazardKind::moving_reach) return true;
    }
    return false;
  };
  const std::uint32_t here = birds_reaching(d.position);
  std::array<Cell, 6> ways{};
  std::size_t n_ways = 0;
  for (const Cell& step : lockgrid::kFaceSteps) {
    const Cell c{d.position.x + step.x, d.position.y + step.y, d.position.z + step.z};
    if (locks_.shape().contains(c) && !blocked_otherwise(c) && birds_reaching(c) < here) ways[n_ways++] = c;
  }
  for (std::size_t i = 1; i < n_ways; ++i) {  // fewest birds first (insertion sort: at most six)
    for (std::size_t j = i; j > 0 && birds_reaching(ways[j]) < birds_reaching(ways[j - 1]); --j) std::swap(ways[j], ways[j - 1]);
  }
  for (std::size_t i = 0; i < n_ways; ++i) {
    if (params_.use_locks && !locks_.try_acquire(locks_.shape().index_of(ways[i]), d.id, tally).acquired) continue;
    d.moving = true;
    d.next = ways[i];
    ++d.avoidance_ticks;
    return true;
  }
  return false;
}

StepResult Navigator::backtrack_step(DroneState& d, const cep::HazardSnapshot* hazards, Draws& draws, lockgrid::HeldTally& tally) {
  ++d.backtrack_tries;
  ++d.avoidance_ticks;
  // Algorithm 3: one of the three axes at random, one cell away from the destination.
  const int axis = static_cast<int>(draws.below(3));
  const std::int32_t delta = component(d.destination, axis) - component(d.position, axis);
  const int dir = delta > 0 ? -1 : delta < 0 ? 1 : (draws.below(2) ? 1 : -1);
  StepResult result{Action::hover, Reason::none};
  if (try_move(d, moved(d.position, axis, dir), hazards, tally)) {
    ++d.backtrack_done;
    result = {Action::move, Reason::backtrack};
  } else {
    ++d.hovers;  // a hazard or a held cell: hover in place
  }
  if (d.backtrack_done >= params_.backtrack_steps || d.backtrack_tries >= params_.backtrack_attempts) {
    d.mode = Mode::flying;  // back to normal flight, exploring from wherever the backtrack led
    d.since_progress = 0;
    d.best_distance = to_go(d, result.action == Action::move ? d.next : d.position);
  }
  return result;
}

void Navigator::complete_move(DroneState& d, lockgrid::HeldTally& tally) {
  if (!d.moving) return;
  const Cell previous = d.position;
  d.position = d.next;
  d.moving = false;
  ++d.moves;
  if (params_.use_locks &&
      locks_.release(locks_.shape().index_of(previous), d.id, tally) != lockgrid::ReleaseResult::released) {
    throw lockgrid::ProtocolError("drone " + std::to_string(d.id) + " did not hold the cell " +
                                  lockgrid::to_string(previous) + " it just left");
  }
  d.hover_run = 0;
  const std::uint32_t distance = to_go(d, d.position);
  if (d.position == d.destination) {
    d.mode = Mode::arrived;
    return;
  }
  if (d.mode != Mode::flying) return;
  if (distance < d.best_distance) {
    d.best_distance = distance;
    d.since_progress = 0;
  } else if (++d.since_progress >= params_.wander_limit && params_.backtrack_steps > 0 && guidance_ == nullptr) {
    // Wandering too long without getting closer: backtrack (not when guided: the distance to go already
    // leads around what is known, and the moves without progress raise the drone's priority instead).
    d.mode = Mode::backtracking;
    ++d.backtrack_episodes;
    d.backtrack_done = 0;
    d.backtrack_tries = 0;
  }
}

void Navigator::abort_move(DroneState& d, lockgrid::HeldTally& tally) {
  if (!d.moving) return;
  d.moving = false;
  if (params_.use_locks && locks_.release(locks_.shape().index_of(d.next), d.id, tally) != lockgrid::ReleaseResult::released) {
    throw lockgrid::ProtocolError("drone " + std::to_string(d.id) + " did not hold the next cell " + lockgrid::to_string(d.next) +
                                  " of the move that did not happen");
  }
}

void Navigator::remove(DroneState& d, lockgrid::HeldTally& tally) {
  if (params_.use_locks) {
    (void)locks_.release(locks_.shape().index_of(d.position), d.id, tally);
    if (d.moving) (void)locks_.release(locks_.shape().index_of(d.next), d.id, tally);
  }
  d.moving = false;
  d.mode = Mode::crashed;
}

}  // namespace swarmgrid::agents
