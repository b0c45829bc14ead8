#include "swarmgrid/runtime/swarm.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <optional>
#include <utility>
#include <stdexcept>

#include "swarmgrid/agents/draws.hpp"
#include "swarmgrid/cep/known_obstacles.hpp"
#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/cep/shards.hpp"
#include "swarmgrid/runtime/tiles.hpp"
#include "deterministic_schedule.hpp"

namespace swarmgrid::runtime {

struct Swarm::Impl {
  SwarmConfig config;
  lockgrid::LockGrid locks;
  cep::EventQueue front;  // what the program's sensors push (events()); routed to the shards each tick
  Tiling tiling;
  cep::ShardPlan plan;
  // One CEP stage per tile, with its prediction sinks (cep/shards.hpp). Rule 1's desired next location of
  // another drone is the next cell it holds in the lock table, checked by the actor's CAS; the sinks get
  // no separate intent source.
  std::vector<std::unique_ptr<cep::CepStage>> stages;
  std::vector<std::unique_ptr<cep::PredictionSinks>> sinks;
  std::vector<std::unique_ptr<cep::KnownObstacleFeed>> feeds;  // per shard: the SObsEvents it admitted
  agents::KnownMap known;
  std::vector<lockgrid::CellIndex> newly_known;  // this tick
  bool awaiting_moved = false;                   // decide() returned; moved() not called yet
  cep::Tick decided_tick = 0;
  std::uint64_t stalls = 0;
  std::optional<agents::RouteFields> fields;     // guided
  std::unique_ptr<agents::GiveWay> give_way;     // guided: made at the first decide(), sized to the drones
  agents::Guidance guidance;
  std::vector<cep::Event> drained;
  std::vector<std::vector<cep::Event>> routed;  // per shard, this tick
  std::vector<std::shared_ptr<const cep::HazardSnapshot>> hazards;  // per tile, this tick
  agents::Navigator navigator;
  std::vector<agents::DroneState> drones;
  std::vector<bool> active;
  std::vector<Decision> decisions;
  TileRunner runner;
  std::vector<std::vector<std::size_t>> tiles;  // each tile's active drones, this tick
  internal::DeterministicSchedule schedule;  // deterministic mode
  SwarmPhaseTimes times;
  // The lock table's held tallies (lockgrid::HeldTally): one per tile for its tasks, each on its own cache
  // line, and one for the calling thread (takeoff, moved(), remove_drone()).
  struct alignas(64) TileTally {
    lockgrid::HeldTally tally;
  };
  std::vector<TileTally> tile_tallies;
  lockgrid::HeldTally own_tally;

  static cep::Zone zone_of(const SwarmConfig& c) {
    const std::int32_t m = c.margin;
    return {static_cast<std::int32_t>(c.x) + 2 * m, static_cast<std::int32_t>(c.y) + 2 * m, static_cast<std::int32_t>(c.z) + 2 * m, -m, -m, -m};
  }
  // The shards' cuts: the tiles' first planes (the border shards also own the margin).
  static cep::ShardPlan plan_of(const SwarmConfig& c, const Tiling& tiling) {
    std::vector<std::int32_t> cuts;
    for (std::uint32_t t = 1; t < tiling.count(); ++t) cuts.push_back(static_cast<std::int32_t>(tiling.first_plane(t)));
    // The queries' reach depends on neither the zone nor the tick (the paper's queries, whose windows the
    // tick only has to fit): asked once of a small stage with the same queries.
    static const std::int32_t reach = [] {
      cep::CepStage probe(cep::StageConfig{cep::Zone{8, 8, 8, 0, 0, 0}, 50, 64});
      const cep::PredictionSinks probe_sinks(probe, nullptr);
      return cep::ShardPlan::reach_of(probe, 3);
    }();
    return cep::ShardPlan(zone_of(c), cuts, reach);
  }

  explicit Impl(const SwarmConfig& c)
      : config(c),
        locks(lockgrid::GridShape(c.x, c.y, c.z)),
        front(c.queue_capacity),
        tiling(Tiling::of(c.z, std::uint64_t{c.x} * c.y, c.tiles, std::max(1u, c.threads))),
        plan(plan_of(c, tiling)),
        known(locks.shape()),
        hazards(plan.size()),
        navigator(c.navigation, locks, c.guided ? &guidance : nullptr),
        runner(std::max(1u, c.threads)),
        tiles(tiling.count()),
        tile_tallies(tiling.count()) {
    for (std::size_t i = 0; i < plan.size(); ++i) {
      cep::StageConfig sc{plan.shard(i).zone, c.tick_ms, c.queue_capacity};
      sc.name_limit = {0, c.static_names, c.bird_names};  // drone names: registered by add_drone
      stages.push_back(std::make_unique<cep::CepStage>(sc));
      sinks.push_back(std::make_unique<cep::PredictionSinks>(*stages.back(), nullptr));
      feeds.push_back(std::make_unique<cep::KnownObstacleFeed>(*stages.back()));
    }
    if (c.guided) {
      fields.emplace(known, c.field_budget);
      guidance.known = &known;
      guidance.fields = &*fields;
    }
  }

  // The cells the shards were told of in tick t join the known map, and the lock table as obstacles (not
  // under the ablations that ignore the predictions or the lock table); guided, the distance fields are
  // repaired for them (in parallel: each field is its own).
  void learn_obstacles(cep::Tick t) {
    newly_known.clear();
    for (const auto& feed : feeds) {
      for (const cep::CellXYZ& c : feed->fresh(t)) {
        const lockgrid::Cell cell{c.x, c.y, c.z};
        if (!locks.shape().contains(cell)) continue;  // in the margin the stage watches
        const lockgrid::CellIndex i = locks.shape().index_of(cell);
        if (!known.add(i)) continue;
        newly_known.push_back(i);
        if (config.navigation.use_locks && config.navigation.use_hazards) (void)locks.mark_static_obstacle(i, own_tally);
      }
    }
    if (!fields || newly_known.empty()) return;  // most ticks: nothing new, no field to visit
    fields->prepare(newly_known);
    runner.run(fields->size(), [&](std::size_t i) { fields->update_one(i); });
    fields->finish();
  }
};

Swarm::Swarm(const SwarmConfig& config) : impl_(std::make_unique<Impl>(config)) {}
Swarm::~Swarm() = default;

lockgrid::DroneId Swarm::add_drone(const lockgrid::Cell& start, const lockgrid::Cell& destination, std::uint32_t move_every) {
  Impl& s = *impl_;
  const auto id = static_cast<lockgrid::DroneId>(s.drones.size());
  (void)s.locks.shape().index_of(destination);  // throws for a destination outside the zone
  agents::DroneState d;
  d.id = id;
  d.name = id;
  d.position = start;
  d.destination = destination;
  d.key = agents::hash_words(s.config.seed, id);
  d.move_every = std::max(1u, move_every);
  if (s.fields) d.field = s.fields->acquire(s.locks.shape().index_of(destination));
  if (!s.navigator.take_off(d, s.own_tally)) {
    if (s.fields) s.fields->release(d.field);
    throw lockgrid::ProtocolError("drone " + std::to_string(id) + ": its start " + lockgrid::to_string(start) + " is held");
  }
  s.drones.push_back(std::move(d));
  for (const auto& stage : s.stages) stage->set_name_limit(cep::StreamType::DroneLocEvent, static_cast<cep::NameId>(s.drones.size()));
  s.active.push_back(true);
  s.decisions.emplace_back();
  return id;
}

cep::EventQueue& Swarm::events() noexcept { return impl_->front; }

std::span<const Decision> Swarm::decide(cep::Tick t) {
  Impl& s = *impl_;
  if (s.awaiting_moved) {
    std::string who = "no drone had a move";
    for (const agents::DroneState& d : s.drones) {
      if (d.moving) {
        who = "drone " + std::to_string(d.id) + " still holds its next cell " + lockgrid::to_string(d.next) + " as well as " + lockgrid::to_string(d.position);
        break;
      }
    }
    throw std::logic_error("Swarm::decide(" + std::to_string(t) + "): the decisions of tick " + std::to_string(s.decided_tick) +
                           " were not confirmed with moved(): " + who);
  }
  s.awaiting_moved = true;
  s.decided_tick = t;
  using Clock = std::chrono::steady_clock;
  const auto ns = [](Clock::duration d) { return std::chrono::duration<double, std::nano>(d).count(); };
  // The CEP shards, one per tile, in parallel: the tick's events routed to the shards that watch them,
  // each shard's matches and predictions, the hazards each tile's actors read.
  const auto started = Clock::now();
  // Last tick's snapshots are let go before the sinks build this tick's, so that one set is alive, not two.
  for (auto& h : s.hazards) h.reset();
  for (auto& r : s.routed) r.clear();
  if (s.stages.size() == 1) {  // one shard watches every event: drained straight into its input, not copied there
    s.routed.resize(1);
    s.front.drain(s.routed[0]);
  } else {
    s.drained.clear();
    s.front.drain(s.drained);
    s.plan.route(s.drained, s.routed);
  }
  s.runner.run(s.stages.size(), [&](std::size_t i) { s.stages[i]->process_tick(t, s.routed[i]); });
  const auto processed = Clock::now();
  s.runner.run(s.stages.size(), [&](std::size_t i) { s.sinks[i]->publish(); });
  s.learn_obstacles(t);
  if (s.config.guided && (!s.give_way || s.give_way->size() < s.drones.size())) {
    s.give_way = std::make_unique<agents::GiveWay>(s.drones.size());
    s.guidance.give_way = s.give_way.get();
  }
  const auto published = Clock::now();
  s.times.cep_ns += ns(processed - started);
  s.times.sinks_ns += ns(published - processed);
  for (std::size_t i = 0; i < s.sinks.size(); ++i) s.hazards[i] = s.sinks[i]->current();
  std::vector<agents::StepResult> results(s.drones.size());
  // The tile of each active drone (tiles.hpp): a tile's actors share a worker and its cache within the
  // tick, and CAS traffic between workers stays at the tile borders.
  for (auto& tile : s.tiles) tile.clear();
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    if (s.active[i]) s.tiles[s.tiling.tile_of(s.drones[i].position.z)].push_back(i);
  }
  // A drone's hazards come from the shard of its tile, which watches everything within the queries' reach.
  const auto snapshot_of = [&](std::size_t tile) { return s.hazards[tile].get(); };
  if (s.config.mode == RunMode::deterministic) {
    // The result of stepping the drones one at a time by priority hash(seed, t, drone), with the tiles
    // of one level of the schedule in parallel (deterministic_schedule.hpp): first the obstacles every
    // drone knows of are marked, then level after level.
    s.runner.run(s.tiles.size(), [&](std::size_t tile) {
      if (s.config.before_tile) s.config.before_tile(tile, t);
      for (std::size_t i : s.tiles[tile]) s.navigator.mark_known_obstacles(s.drones[i], snapshot_of(tile), s.tile_tallies[tile].tally);
    });
    s.schedule.plan(s.config.seed, t, s.drones, s.active, s.locks, s.tiling, s.runner);
    for (std::size_t level = 0; level < s.schedule.levels(); ++level) {
      s.runner.run(s.tiles.size(), [&](std::size_t tile) {
        lockgrid::HeldTally& tally = s.tile_tallies[tile].tally;
        s.schedule.for_each(level, tile, [&](std::uint32_t i) { results[i] = s.navigator.step(s.drones[i], snapshot_of(tile), t, tally); });
      });
    }
  } else {
    // One task per tile; each writes only its drones' states and results.
    s.runner.run(s.tiles.size(), [&](std::size_t tile) {
      if (s.config.before_tile) s.config.before_tile(tile, t);
      lockgrid::HeldTally& tally = s.tile_tallies[tile].tally;
      for (std::size_t i : s.tiles[tile]) results[i] = s.navigator.step(s.drones[i], snapshot_of(tile), t, tally);
    });
  }
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    Decision& d = s.decisions[i];
    if (!s.active[i]) {
      d = {Decision::Kind::removed, s.drones[i].position, agents::Reason::none};
    } else if (results[i].action == agents::Action::move) {
      d = {Decision::Kind::move, s.drones[i].next, results[i].reason};
    } else {
      d = {results[i].action == agents::Action::arrived ? Decision::Kind::arrived : Decision::Kind::hover,
           s.drones[i].position, results[i].reason == agents::Reason::resting ? agents::Reason::resting : agents::Reason::none};
    }
  }
  s.times.actors_ns += ns(Clock::now() - published);
  return s.decisions;
}

void Swarm::moved() {
  Impl& s = *impl_;
  s.awaiting_moved = false;
  const auto started = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    if (s.active[i] && s.drones[i].moving) s.navigator.complete_move(s.drones[i], s.own_tally);  // release the previous cell
  }
  s.times.release_ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - started).count();
}

void Swarm::moved(std::span<const lockgrid::Cell> positions) {
  Impl& s = *impl_;
  if (positions.size() != s.drones.size()) {
    throw std::logic_error("Swarm::moved: " + std::to_string(positions.size()) + " positions for " + std::to_string(s.drones.size()) + " drones");
  }
  // Every report checked before anything changes.
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    const agents::DroneState& d = s.drones[i];
    if (!s.active[i] || positions[i] == d.position || (d.moving && positions[i] == d.next)) continue;
    throw std::logic_error("Swarm::moved: drone " + std::to_string(i) + " is reported at " + lockgrid::to_string(positions[i]) +
                           (d.moving ? ", neither its next cell " + lockgrid::to_string(d.next) + " nor" : ", not") + " its cell " +
                           lockgrid::to_string(d.position));
  }
  s.awaiting_moved = false;
  const auto started = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    agents::DroneState& d = s.drones[i];
    if (!s.active[i] || !d.moving) continue;
    if (positions[i] == d.next) {
      s.navigator.complete_move(d, s.own_tally);  // moved: release the previous cell
    } else {
      s.navigator.abort_move(d, s.own_tally);  // still at its cell: keep it, release the next one
      ++s.stalls;
    }
  }
  s.times.release_ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - started).count();
}

std::uint64_t Swarm::stalls() const noexcept { return impl_->stalls; }

void Swarm::set_destination(lockgrid::DroneId d, const lockgrid::Cell& destination) {
  Impl& s = *impl_;
  if (d >= s.drones.size()) throw std::out_of_range("no drone " + std::to_string(d));
  const lockgrid::CellIndex target = s.locks.shape().index_of(destination);  // throws for a cell outside the zone
  if (s.fields) {
    // The new field first, so that a destination shared with the old one keeps its field.
    const std::uint32_t slot = s.fields->acquire(target);
    s.fields->release(s.drones[d].field);
    s.drones[d].field = slot;
  }
  s.navigator.retarget(s.drones[d], destination);
}

void Swarm::remove_drone(lockgrid::DroneId d) {
  Impl& s = *impl_;
  if (d >= s.drones.size()) throw std::out_of_range("no drone " + std::to_string(d));
  if (!s.active[d]) return;
  s.active[d] = false;
  s.navigator.remove(s.drones[d], s.own_tally);
  if (s.fields) s.fields->release(std::exchange(s.drones[d].field, agents::RouteFields::kNoField));
}

std::size_t Swarm::size() const noexcept { return impl_->drones.size(); }
const agents::DroneState& Swarm::drone(lockgrid::DroneId d) const { return impl_->drones.at(d); }
const lockgrid::LockGrid& Swarm::locks() const noexcept { return impl_->locks; }
std::size_t Swarm::shards() const noexcept { return impl_->stages.size(); }
const cep::CepStage& Swarm::shard(std::size_t i) const { return *impl_->stages.at(i); }
std::uint64_t Swarm::events_received() const noexcept { return impl_->front.counters().drained; }
cep::StageCounters Swarm::counters() const noexcept {
  cep::StageCounters sum;
  for (const auto& stage : impl_->stages) {
    const cep::StageCounters& c = stage->counters();
    sum.drained += c.drained;
    sum.admitted += c.admitted;
    sum.late += c.late;
    sum.early += c.early;
    sum.early_dropped += c.early_dropped;
    sum.held += c.held;
    sum.out_of_range += c.out_of_range;
    sum.duplicates += c.duplicates;
    sum.unknown_names += c.unknown_names;
    sum.matches += c.matches;
    for (std::size_t k = 0; k < cep::kStreamTypes; ++k) {
      sum.drained_of[k] += c.drained_of[k];
      sum.admitted_of[k] += c.admitted_of[k];
      sum.rejected_of[k] += c.rejected_of[k];
      sum.held_of[k] += c.held_of[k];
    }
  }
  return sum;
}
std::uint64_t Swarm::matches() const noexcept {
  std::uint64_t n = 0;
  for (const auto& stage : impl_->stages) n += stage->counters().matches;
  return n;
}
const SwarmPhaseTimes& Swarm::phase_times() const noexcept { return impl_->times; }
unsigned Swarm::max_tile_concurrency() const noexcept { return impl_->runner.max_concurrency(); }
const agents::KnownMap& Swarm::known_obstacles() const noexcept { return impl_->known; }
lockgrid::HeldTally Swarm::held() const noexcept {
  lockgrid::HeldTally sum = impl_->own_tally;
  for (const auto& t : impl_->tile_tallies) sum += t.tally;
  return sum;
}

}  // namespace swarmgrid::runtime
