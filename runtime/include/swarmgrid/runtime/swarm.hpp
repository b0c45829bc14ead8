#pragma once
// Swarm: the embedding API. The paper's system (CEP stage, prediction sinks, lock table, UAV actors) for a
// program that flies drones, real or simulated: the simulator (approaches/: `proposed`) is one client of it.
//
// USE, per tick t:
//   1. the program's sensors push the tick's DroneLocEvent / SObsEvent / MObsEvent (stamped with t) through
//      producers of events() (one EventQueue::Producer per sensor thread; any thread);
//   2. decide(t) drains them, runs the CEP stage and the prediction rules, then every drone's actor step,
//      and returns each drone's decision: move to `next` (its cell is now held for it), hover, or arrived.
//      The zone is cut into tiles (tiles.hpp), each with its own CEP shard (cep/shards.hpp: the events
//      within the queries' reach of the tile) and its actors, run as tasks on a oneTBB arena: in
//      concurrent mode the actors race on the lock table; in deterministic mode they step as if one at a
//      time by priority hash(seed, t, drone), the result the same for any threads and tiles;
//   3. the program executes the moves (flies the drones there) and calls moved(), which releases the cells
//      the drones left (the lock protocol: acquire next, move, release previous); or moved(positions) with
//      where each drone is now, read back: a drone found at its previous cell (a stall, a gust) keeps it
//      and its next cell is released instead.
// MISUSE is a std::logic_error naming the drone, never a silently broken invariant: decide() again before
// moved(), a drone reported neither at its decided next cell nor at its previous one, an unknown drone id
// (std::out_of_range).
// A drone that crashed or leaves the mission is taken out with remove_drone().
//
// What the Swarm knows of the world is what it was told: obstacles only through the events; drones are
// assumed to execute the moves they were given (their positions are the Swarm's, not read back from events).
// Every static obstacle reported (every SObsEvent the shards admit, cep::KnownObstacleFeed) joins the
// known-obstacle map (agents::KnownMap), which never forgets, and is marked in the lock table as it does.
//
// THREAD SAFETY: events() producers may push from any threads, concurrently with decide(). decide(),
// moved(), add_drone() and remove_drone() are called from one thread, in that order per tick.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "swarmgrid/agents/navigator.hpp"
#include "swarmgrid/cep/event_queue.hpp"
#include "swarmgrid/cep/stage.hpp"
#include "swarmgrid/lockgrid/lock_grid.hpp"
#include "swarmgrid/runtime/run_config.hpp"

namespace swarmgrid::runtime {

struct SwarmConfig {
  std::uint32_t x = 10, y = 10, z = 10;  // the flying zone, in cells
  std::int32_t margin = 2;               // cells around the zone that the CEP stage watches (sensing range):
                                         // what approaches from outside is seen before it enters
  std::int64_t tick_ms = 50;
  agents::NavigationParams navigation;
  RunMode mode = RunMode::concurrent;
  unsigned threads = 1;
  std::uint32_t tiles = 0;               // tiles.hpp, each with its CEP shard: 0 for the default of `threads`
  std::uint64_t seed = 1;                // the drones' stochastic choices, and the deterministic order
  // The ingest queue's bound: at least the events of one tick (a DroneLocEvent per drone, an MObsEvent
  // per bird in range, an SObsEvent per static obstacle first seen), or pushes are refused.
  std::size_t queue_capacity = 1u << 20;
  // The `guided` step (agents/navigator.hpp, GUIDED): distance fields over the known map and giving way.
  bool guided = false;
  // Guided: the distance fields' memory (4 bytes a cell, one field per destination in use); a destination
  // past it is steered to by the Manhattan distance.
  std::uint64_t field_budget = std::uint64_t{1} << 30;
  // The names the CEP shards admit (cep::StageConfig::name_limit): a drone's is its id, registered by
  // add_drone; static obstacles' and birds' below these. An event with another name is refused and
  // counted (counters().unknown_names), never allocated for.
  cep::NameId static_names = cep::StageConfig::kDefaultNameLimit;
  cep::NameId bird_names = cep::StageConfig::kDefaultNameLimit;
  // Called by each tile's actor task before its drones step, on the task's worker, with the tile and the
  // tick (the slow-worker fault, faults.hpp; a test's probe). Must be safe to call from the workers at once.
  std::function<void(std::size_t tile, cep::Tick t)> before_tile;
};

// Where decide() and moved() spend their time, nanoseconds summed over the ticks (steady_clock, read four
// times a tick).
struct SwarmPhaseTimes {
  double cep_ns = 0;     // CepStage::process_tick: drain, admit, windows, matches (the sinks' calls included)
  double sinks_ns = 0;   // PredictionSinks::publish: the hazard snapshot; the known map and its fields
  double actors_ns = 0;  // the actors' steps (decide, lock) and the decisions
  double release_ns = 0; // moved(): the previous cells released
};

struct Decision {
  enum class Kind : std::uint8_t { move, hover, arrived, removed };
  Kind kind = Kind::hover;
  lockgrid::Cell next;  // move: the cell to fly to (held for the drone until it has left its current one)
  agents::Reason reason = agents::Reason::none;  // move: why this cell; hover: resting (not its turn) or none
};

class Swarm {
 public:
  explicit Swarm(const SwarmConfig& config);
  ~Swarm();
  Swarm(const Swarm&) = delete;
  Swarm& operator=(const Swarm&) = delete;

  // Registers a drone at its start (takeoff: its cell is acquired). Its id is also its name in the events
  // (DroneLocEvent::droneName). Throws std::out_of_range for a cell outside the zone and
  // lockgrid::ProtocolError if the start is held. Before the first decide().
  // move_every: the drone moves at most once every move_every ticks, on its turns (agents::moves_at with
  // its key hash(seed, id)), resting in between (Decision::Kind::hover, agents::Reason::resting).
  lockgrid::DroneId add_drone(const lockgrid::Cell& start, const lockgrid::Cell& destination, std::uint32_t move_every = 1);

  // Where the program's sensors push their events.
  cep::EventQueue& events() noexcept;

  // One tick (see USE): one decision per drone, indexed by drone id, valid until the next call.
  std::span<const Decision> decide(cep::Tick t);
  // The moves of the last decide() were executed: releases the cells the drones left.
  void moved();
  // The same, with each drone's cell now, by drone id (removed drones' entries are not read): a drone at
  // its next cell moved, one at its previous cell did not (its next cell is released); anywhere else is
  // a std::logic_error naming it, thrown before anything changed.
  void moved(std::span<const lockgrid::Cell> positions);
  // Moves decided but found not to have happened (moved(positions)), since construction.
  std::uint64_t stalls() const noexcept;
  // The drone leaves the mission (crashed, landed elsewhere): its cells are released.
  void remove_drone(lockgrid::DroneId d);
  // A new destination for drone d (lifelong flight: it arrived and is given the next one): it flies again
  // from where it is, its progress bookkeeping restarted. Throws std::out_of_range for a cell outside the
  // zone or an unknown drone. Between moved() and the next decide().
  void set_destination(lockgrid::DroneId d, const lockgrid::Cell& destination);

  std::size_t size() const noexcept;
  const agents::DroneState& drone(lockgrid::DroneId d) const;
  const lockgrid::LockGrid& locks() const noexcept;
  // What the Swarm's lock-table operations left held (lockgrid::HeldTally, summed over its workers): the
  // cells drones hold and the cells marked as obstacles. Between calls (quiescent).
  lockgrid::HeldTally held() const noexcept;
  // The CEP shards, one per tile (cep/shards.hpp): how many, and each one's stage.
  std::size_t shards() const noexcept;
  const cep::CepStage& shard(std::size_t i) const;
  // Events drained from events() so far; matches of every query over the shards (a match within reach
  // of a tile border is found by each shard that watches both its events).
  std::uint64_t events_received() const noexcept;
  std::uint64_t matches() const noexcept;
  // The shards' counters summed (an event routed to two shards is counted by each): what they admitted,
  // and refused as late, early beyond the bound, out of range or duplicate (cep/stage.hpp).
  cep::StageCounters counters() const noexcept;
  const SwarmPhaseTimes& phase_times() const noexcept;
  // The most tile tasks seen running at once (TileRunner::max_concurrency): 1 on a serial schedule.
  unsigned max_tile_concurrency() const noexcept;
  // The static obstacles known so far (see above).
  const agents::KnownMap& known_obstacles() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swarmgrid::runtime
