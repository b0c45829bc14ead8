#pragma once
// The paper's navigation, one UAV actor step at a time (Sections 3.2-3.4, Algorithms 2 and 3): the
// approach called `proposed`; and its variant `guided` (GUIDED below).
//
// A STEP (Navigator::step) is one non-blocking attempt that returns; it never waits or spins:
//   0. An arrived drone stays, holding its cell (DESIGN.md "Arrival").
//   1. Evade: if a detected moving obstacle can enter the drone's cell next (the cell is among its hazards),
//      the drone tries every move out of the way, toward the destination first (safety first, beyond the
//      paper's text, which is silent on a bird approaching a drone).
//   2. Normal flight: a stochastic greedy choice among the axes that reduce the distance to the destination
//      (random order). A desired next cell is refused if it is among the drone's hazards (rules 1-3,
//      published by the CEP sinks) and otherwise tried with a CAS on the lock table; a held cell (another
//      drone's current or next cell, a detected static obstacle) fails at once.
//   3. Redirect (Algorithm 2, line 1): if no greedy move was possible, the sideways moves (the axes on which
//      the drone is already aligned with its destination), in random order, under the same checks.
//   4. Hover (Algorithm 2, line 3): no move was possible; the drone keeps its cell.
//   5. Backtrack (Algorithm 2, line 5; Algorithm 3): after hovering `hover_patience` ticks in a row, or
//      `wander_limit` steps without getting closer than its best distance so far, the drone enters the
//      backtrack mode: each step it chooses one axis at random and tries to move one cell away from its
//      destination (hazards and locks still apply; otherwise it hovers), until it has backtracked
//      `backtrack_steps` cells or spent `backtrack_attempts` attempts; then normal flight resumes.
// A successful attempt leaves the drone holding two cells (current and next); the runtime moves it and
// then calls complete_move, which releases the previous cell (the lock protocol, lockgrid/).
//
// GUIDED (the `guided` approach, when constructed with a Guidance): the same step with two changes, in
// guided_step.cpp. The drone steers by its distance to go over the known obstacles (route_fields.hpp:
// shortest paths over every static obstacle the swarm has been told of, unknown cells taken as free), not by
// the Manhattan distance: it takes the nearest free cell that is nearer its destination, by distance then
// at random. And it gives way (give_way.hpp): when its nearest such cell is held by a drone of lower
// priority it asks that drone to move and hovers; a drone asked by a higher priority than its own moves
// out of the way (to its nearest free cell, farther or not), even from its destination, or passes the
// request on to the holder of its nearest cell. Priority, as PIBT's: the older leg first (the tick the
// drone took off or was given its destination: a drone that has waited longest outranks the others, and
// none starves), then its key; 0 at its destination. Hazards (rules 1-3), evasion, hover and backtrack
// are as above, the lock table the only source of drone-drone safety; a drone threatened by a bird and
// boxed in takes the way the fewest birds reach (1b), like any other.
//
// The Navigator reads only what the drone knows: its own state, its hazards (sensed obstacles and drones,
// through the CEP) and the lock table. It never sees the World.
//
// THREAD SAFETY: step() and complete_move() for different drones may run concurrently (each drone's state
// is its own; the lock table and the hazard snapshot are safe for concurrent use).

#include <cstdint>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/agents/give_way.hpp"
#include "swarmgrid/agents/known_map.hpp"
#include "swarmgrid/agents/route_fields.hpp"
#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/lockgrid/lock_grid.hpp"

namespace swarmgrid::agents {

using lockgrid::Cell;
using lockgrid::DroneId;

// The avoidance parameters of Algorithms 2 and 3, set per scenario.
struct NavigationParams {
  std::uint32_t hover_patience = 3;      // hover ticks in a row before backtracking ("hovers for too long")
  std::uint32_t wander_limit = 12;       // steps without a new best distance before backtracking ("too long
                                         // to find a suitable collision-free route")
  std::uint32_t backtrack_steps = 2;     // cells to backtrack ("the required number of backtrack steps")
  std::uint32_t backtrack_attempts = 6;  // attempts before giving up ("the maximum number of attempts")
  bool use_hazards = true;               // ablation: false ignores the CEP predictions
  bool use_locks = true;                 // ablation: false moves without the lock table
  bool evade_moving = true;              // step 1 above (a variant's choice; `proposed` keeps it on)
  std::uint32_t guided_hover_patience = 6;  // guided: hover ticks in a row before backtracking, those it
                                            // waits for a bird on its way not counted (Navigator::hover)
};

enum class Mode : std::uint8_t { flying, backtracking, arrived, crashed };
enum class Action : std::uint8_t { move, hover, arrived };
// resting: not the drone's turn to move (DroneState::move_every).
enum class Reason : std::uint8_t { none, greedy, redirect, evade, backtrack, resting };

struct DroneState {
  DroneId id = 0;
  cep::NameId name = 0;  // its name in the CEP (the runtime uses id == name)
  Cell position;
  Cell destination;
  Mode mode = Mode::flying;
  // Pending move: set by step() when it acquired `next`, cleared by complete_move().
  bool moving = false;
  Cell next;
  // Algorithm 2 and 3 bookkeeping.
  std::uint32_t hover_run = 0;
  std::uint32_t since_progress = 0;
  std::uint32_t best_distance = 0;
  std::uint32_t backtrack_done = 0;
  std::uint32_t backtrack_tries = 0;
  // Metrics.
  std::uint64_t moves = 0;
  std::uint64_t hovers = 0;
  std::uint64_t backtrack_episodes = 0;
  std::uint64_t avoidance_ticks = 0;  // ticks redirecting, hovering, evading or backtracking (CAT)
  // Guided: the slot of its destination's distance field (route_fields.hpp), kNoField for none.
  std::uint32_t field = RouteFields::kNoField;
  // Guided: the steps taken on this leg (since takeoff or the last new destination): tick - leg_ticks is
  // when the leg began, its priority's base.
  std::uint32_t leg_ticks = 0;
  // Its random choices: the k-th at tick t is hash(key, t, k) (draws.hpp), key = hash(seed, drone).
  std::uint64_t key = 0;
  // Heterogeneous speeds: it moves at most once every move_every ticks, on its turns (draws.hpp:
  // moves_at), and rests on the others: no move, no lock, no bookkeeping (its patience counts turns).
  std::uint32_t move_every = 1;
};

struct StepResult {
  Action action = Action::hover;
  Reason reason = Reason::none;
};

std::uint32_t manhattan(const Cell& a, const Cell& b) noexcept;

// What the guided step reads beside the lock table and the hazards; owned by the runtime, and written by it
// only between steps (known map, fields) or through GiveWay's atomics.
struct Guidance {
  const KnownMap* known = nullptr;
  const RouteFields* fields = nullptr;
  GiveWay* give_way = nullptr;
};

class Navigator {
 public:
  // `guidance` null: the paper's step (`proposed`); otherwise the guided one (see GUIDED above).
  Navigator(const NavigationParams& params, lockgrid::LockGrid& locks, const Guidance* guidance = nullptr)
      : params_(params), locks_(locks), guidance_(guidance) {}

  // Every operation on the lock table counts its successes in the caller's `tally` (lockgrid::HeldTally:
  // one per worker, summed at quiescence, what the auditor checks the table against).
  // Initialises a drone at its start (takeoff): acquires the start cell. Returns false if it is held.
  bool take_off(DroneState& d, lockgrid::HeldTally& tally);
  // One non-blocking attempt at tick `tick` (see the file comment). `hazards` may be null (no snapshot yet).
  // Its random choices are Draws(d.key, tick): the same drone state, hazards and lock table give the same
  // step whichever thread runs it.
  StepResult step(DroneState& d, const cep::HazardSnapshot* hazards, std::uint64_t tick, lockgrid::HeldTally& tally);
  // After the runtime moved the drone to d.next: releases the previous cell. Throws
  // lockgrid::ProtocolError if the drone did not hold it (a bug, never silent).
  void complete_move(DroneState& d, lockgrid::HeldTally& tally);
  // The runtime found the drone still at its cell after a decided move (a stall): it keeps its cell, and
  // the next one is released. Throws lockgrid::ProtocolError if it did not hold the next cell.
  void abort_move(DroneState& d, lockgrid::HeldTally& tally);
  // A drone that crashed leaves the mission: its cells are released.
  void remove(DroneState& d, lockgrid::HeldTally& tally);
  // A new destination (lifelong flight): the drone flies toward it from where it is, in normal flight,
  // its progress and backtrack bookkeeping restarted. A crashed drone stays crashed.
  void retarget(DroneState& d, const Cell& destination) const;

  // A detected static obstacle among the drone's hazards becomes a permanent holder of its cell in the
  // lock table (never from ground truth). step() does it first; the runtime may do it for every drone
  // before any steps (idempotent, and the marked set does not depend on the order).
  void mark_known_obstacles(const DroneState& d, const cep::HazardSnapshot* hazards, lockgrid::HeldTally& tally);

  const NavigationParams& params() const noexcept { return params_; }
  // The drone's distance to go from c: over the known map when guided and its destination has a field
  // (RouteFields::acquire), the Manhattan distance otherwise.
  std::uint32_t to_go(const DroneState& d, const Cell& c) const noexcept;
  // Guided: the priority of d (see GUIDED above) at distance to go `here`, at tick `tick`.
  static std::uint32_t priority_of(const DroneState& d, std::uint32_t here, std::uint64_t tick) noexcept;

 private:
  StepResult guided_step(DroneState& d, const cep::HazardSnapshot* hazards, std::uint64_t tick, lockgrid::HeldTally& tally, bool threatened);
  StepResult hover(DroneState& d, bool bird_in_the_way);
  bool evade_least_reached(DroneState& d, const cep::HazardSnapshot* hazards, lockgrid::HeldTally& tally);
  bool allowed(const DroneState& d, const Cell& c, const cep::HazardSnapshot* hazards) const;
  // Guided: what of the drone's hazards stands in c: rules 2 and 3 (rule 1's too without the lock table;
  // with it, the lock table decides); a bird (its cell or reach) only if nothing else does.
  enum class Obstruction : std::uint8_t { none, bird, other };
  Obstruction obstruction(const DroneState& d, const Cell& c, const cep::HazardSnapshot* hazards) const;
  bool try_move(DroneState& d, const Cell& c, const cep::HazardSnapshot* hazards, lockgrid::HeldTally& tally);
  StepResult backtrack_step(DroneState& d, const cep::HazardSnapshot* hazards, Draws& draws, lockgrid::HeldTally& tally);

  NavigationParams params_;
  lockgrid::LockGrid& locks_;
  const Guidance* guidance_;
};

}  // namespace swarmgrid::agents
