#pragma once
// A mission: the flying zone, the drones' starts and destinations, the static obstacles, the moving
// obstacle model, sensing and the avoidance parameters. Generated for the paper's experiments (Table 3) or
// read from a JSON file (schema in docs/scenario.md); validated before any run.

#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "swarmgrid/agents/navigator.hpp"
#include "swarmgrid/lockgrid/grid_shape.hpp"

namespace swarmgrid::runtime {

using lockgrid::Cell;

// Paper eq. 1: dis_s = 2 Sp (2 Cl + Pt); the cell spacing must satisfy dis_s <= dis <= sen_r.
struct SafeDistance {
  double spacing_m = 10.0;           // dis
  double max_speed_mps = 5.0;        // Sp
  double comm_latency_s = 0.2;       // Cl
  double processing_time_s = 0.5;    // Pt
  double sensing_range_m = 30.0;     // sen_r
  double safe_distance_m() const { return 2.0 * max_speed_mps * (2.0 * comm_latency_s + processing_time_s); }
};

struct BirdModel {
  std::uint32_t count = 0;          // initial population (kept near it: a bird that leaves is replaced)
  std::uint32_t move_every = 5;     // K: one cell every K ticks
  std::vector<Cell> initial;        // empty: drawn from the seed
};

struct Scenario {
  std::string name;
  std::uint32_t x = 10, y = 10, z = 10;
  SafeDistance safety;
  std::int32_t sensing_range = 2;   // cells, L-inf
  std::vector<Cell> starts;
  std::vector<Cell> destinations;
  // Heterogeneous speeds: drone i moves at most once every move_every[i] ticks (agents::moves_at: on the
  // ticks of its own phase), resting in between; empty: every drone may move every tick.
  std::vector<std::uint32_t> move_every;
  std::vector<Cell> static_obstacles;
  BirdModel birds;
  agents::NavigationParams navigation;
  std::uint64_t seed = 1;
  std::uint32_t max_ticks = 2000;
  std::int64_t tick_ms = 50;
  // Lifelong flight (DESIGN.md): a drone that arrives is given its next destination (World::
  // lifelong_destination), so the load per tick stays constant and the run lasts max_ticks. No drone
  // ever arrives for good: completion and the route metrics (ARL, LLR, lower bounds) do not apply;
  // TickPhaseTimes::arrivals counts the destinations reached.
  bool lifelong = false;
  // The map known at takeoff (MAPF's setting, `--known-map`): every static obstacle is reported as an
  // SObsEvent at tick 0, so that the drones still learn the map only from events, all of it at once.
  bool known_map = false;
  // MAPF's end (MovingAI instances): the run ends when every drone is at its destination at once, not when
  // each has arrived once (a drone that gave way from its destination must be back).
  bool all_at_once = false;

  lockgrid::GridShape shape() const { return lockgrid::GridShape(x, y, z); }
};

// A scenario that cannot be flown: the message names the file (if any), the field and the reason.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The paper's experiments (Table 3): 1 small, 2 large, 3 cluttered, 4 high risk. Starts and destinations
// unique and obstacle-free, every destination reachable on the static map (an instance that fails is
// redrawn from the same seed stream). Throws std::out_of_range for another number.
Scenario paper_experiment(int experiment, std::uint64_t seed);

// What a run of s allocates, roughly, from its sizes alone: per cell the lock table (4 bytes), the World
// (1.1), the static map and its searches (13) and the CEP stage's block offsets (~1); per drone its actor,
// its events in the CEP windows, index and hazards and the tick loop's and auditor's records (~3 KB, as
// measured at 10^6 drones: docs/scaling.md); per bird and per static obstacle their reports and records.
inline constexpr std::uint64_t kBytesPerCell = 20, kBytesPerDrone = 3072, kBytesPerBird = 1024, kBytesPerStatic = 64;
std::uint64_t memory_estimate(const Scenario& s);
inline constexpr std::uint64_t kDefaultMaxMemory = std::uint64_t{8} << 30;
inline constexpr std::int32_t kMaxSensingRange = 32;
inline constexpr std::uint32_t kMaxMoveEvery = 1000;  // a drone's and a bird's move period, in ticks
// Heterogeneous speeds for any scenario (`--move-every LIST`): drone i moves every periods[k] ticks, k
// drawn as hash(seed, i) over the list, so that each period has its share of the drones and the same seed
// gives the same speeds.
void assign_move_every(Scenario& s, const std::vector<std::uint32_t>& periods);
// Drone i's move period in s (1 without heterogeneous speeds).
inline std::uint32_t move_every_of(const Scenario& s, std::size_t i) { return s.move_every.empty() ? 1u : s.move_every[i]; }

// Checks everything a run relies on; throws ScenarioError naming `source`, the field and the reason:
// sizes first (the memory estimate against max_memory, the sensing range at most kMaxSensingRange), then
// cells inside the zone, unique starts and destinations, none on a static obstacle, every destination
// reachable from its start on the static map, eq. 1, positive counts and ticks.
void validate(const Scenario& s, const std::string& source = "scenario", std::uint64_t max_memory = kDefaultMaxMemory);
// The memory estimate alone against max_memory (validate's first check): ScenarioError naming source.
void check_memory(const Scenario& s, const std::string& source, std::uint64_t max_memory);

// Reads a scenario file (JSON, docs/scenario.md) and validates it.
Scenario load_scenario(const std::string& path, std::uint64_t max_memory = kDefaultMaxMemory);
// The same from a stream, its messages naming `path`.
Scenario parse_scenario(std::istream& in, const std::string& path, std::uint64_t max_memory = kDefaultMaxMemory);

// The static map of a scenario, built once: which cells are free, which free cells are connected to each
// other (one flood fill), and shortest path lengths on it (A* with the Manhattan distance, which never
// overestimates on a 6-connected grid, so the lengths are exact; an unreachable pair is answered from the
// components without a search). Not thread-safe: the searches share scratch space.
class StaticMap {
 public:
  explicit StaticMap(const Scenario& s);
  // Both cells inside the zone, free, and connected.
  bool reachable(const Cell& a, const Cell& b) const noexcept;
  // Length of the shortest face-connected path from a to b avoiding the static obstacles, or -1.
  std::int64_t shortest_path_length(const Cell& a, const Cell& b);

 private:
  lockgrid::GridShape shape_;
  std::vector<std::uint8_t> blocked_;
  std::vector<std::uint32_t> component_;  // per cell: 0 if blocked, else its component's number
  std::vector<std::uint32_t> g_, seen_;   // A* scratch: cost so far, valid where seen_ == search_
  std::uint32_t search_ = 0;
};

// StaticMap(s).shortest_path_length(a, b), for a single query.
std::int64_t shortest_path_length(const Scenario& s, const Cell& a, const Cell& b);

}  // namespace swarmgrid::runtime
