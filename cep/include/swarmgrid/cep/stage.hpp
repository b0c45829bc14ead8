#pragma once
// CepStage: the complex event processing stage (paper Section 3.1) — ingest, windows, compiled queries,
// matches to sinks. Single-threaded by design: many producers feed it through the MPSC EventQueue, one
// consumer (the thread calling process_tick) runs it. Matches go to each query's sink during the tick, in
// batches of bounded size, the last one at the tick's end.
//
// A TICK (process_tick(t)), in this order:
//   1. drain: every event queued so far (the queue is FIFO per producer only; no global order is assumed).
//   2. admit, by rule, each counted (StageCounters):
//        - late:          stamped with a tick already processed (< t): dropped; its window state is gone;
//        - early:         stamped with a later tick (> t): held back until that tick (bounded by the queue's
//                         capacity; beyond it, dropped and counted as early_dropped);
//        - out_of_range:  a coordinate outside the zone: dropped;
//        - unknown_names: a name at or above its stream's limit (StageConfig::name_limit): never
//                         registered, dropped without allocating for it;
//        - duplicate:     a second DroneLocEvent or MObsEvent of the same entity in the same tick, or a second
//                         SObsEvent of the same static obstacle ever (a static obstacle is reported once):
//                         the first one drained is kept (for one producer, the first pushed).
//   3. order: the admitted events by (4x4x4 block of the zone, from its corner, with one block of padding
//      around the zone (the block coordinates start at 1); blocks in bands of StageConfig::band_rows rows
//      of blocks along y, from y = 0 (the padding row), band by band, each band plane by plane (z), row by
//      row (y), block by block (x); then stream: SObsEvent, MObsEvent, DroneLocEvent; cell within the block,
//      x fastest; name id): within one
//      stream, by block, cell and name; the streams interleaved block by block, so that a block's arrivals of
//      every stream, which probe the same rows of the index, run one after another. What an arrival sees of
//      the tick's other arrivals is fixed by the stream order, not by when it runs: a window over an earlier
//      stream shows it all of them, one over a later stream none, its own stream's window those before it
//      in this order (each window's horizon, stage.cpp). Over time
//      windows the set of matches a tick emits does not depend on this order (a pair is emitted when its
//      later event arrives, whichever that is); over a std:unique window it does (an arrival replaces its
//      key's previous event, which the tick's earlier arrivals saw and its later ones do not), which is why
//      the order is a rule and the reference evaluator follows it. It also makes the emission sequence
//      deterministic and walks the zone block by block, so consecutive probes read neighbouring runs of the
//      window index.
//   4. expire: a win:time(d) window drops the events that arrived at t0 with t0 + d <= t (d in ticks,
//      duration / tick length, rounded up), before any event of tick t is matched.
//   5. arrive, one event at a time: it enters every window over its stream, then every query over its stream
//      matches it against the other window's current contents, in each orientation the event can take; a
//      self-join emits both orientations, as Esper does, and a pair of an event with itself at most once
//      (the where clause, e.g. A.droneName != B.droneName, is what removes it).
//   6. emit: each query's sink receives the tick's matches in one or more MatchBatch calls: while arrivals are
//      matched, a query's matches are handed over whenever it holds StageConfig::sink_batch or more (so the
//      buffer stays small, in cache, and its memory bounded by the batch size and one arrival's matches
//      instead of growing with the tick), and once after the last arrival with the rest, even when there
//      are none (MatchBatch::last_of_tick(); first_of_tick() marks the tick's first call). The calls come
//      in emission order; a sink that needs the whole tick gathers until last_of_tick(). A sink must not call
//      back into the stage; an exception it throws leaves process_tick, and that tick's later arrivals are
//      not matched (the windows hold them: the next tick runs normally).
//
// QUERIES: a two-stream query whose where clause bounds the two events' x, y and z differences with range
// tests (x in [B.x - 2 : B.x + 2], or equalities A.x = B.x) compiles to a SPATIAL join: both windows keep a
// block index (the zone in 4x4x4-cell blocks; the window's events in one array sorted by block, rebuilt
// each tick by a merge), the compiler enumerates the cell offsets that satisfy every coordinate-only
// condition (e.g. the paper's `A.x = B.x or A.y = B.y or A.z = B.z` keeps 61 of the 125 offsets in a 5x5x5
// box) and turns them, for each position of an arriving event within its block, into rows of x-adjacent
// blocks to read and a 64-bit mask of each block's cells, so an arriving event reads a few runs of the index
// (4 rows of 2 blocks for the paper's 5x5x5 box) and keeps the entries whose cell is in their block's mask
// (64 at a time with AVX-512, 32 with AVX2, where the CPU has them: StageConfig::scan). An arrival sees only what arrived before it (a horizon per
// window, stage.cpp). The remaining conditions (A.droneName != B.droneName) are checked per candidate.
// PAIRED SCANS (the AVX-512 and AVX2 kernels): when an arrival probes two time windows with the same rows (the drone's
// Listing 1 probe of the drone window and Listing 3 probe of the birds' window: the same 5x5x5 shape), the
// two windows share one index (each entry tagged with its window) and the two probes become one scan of the
// rows whose hits are split by tag into the two queries' matches (QueryPlan::paired_with); a probe of either
// window alone keeps its own tag's entries.
// Every other shape (one stream, no where clause, a condition on absolute values only, an unbounded box)
// runs on the GENERAL path: a nested loop over the other window. plan() says which.
//
// MEMORY: a win:time window over live entities holds at most (entities) x (window length in ticks) events;
// the SObsEvent window holds one event per detected static obstacle (duplicates are refused), whatever its
// length; a std:unique(key) window holds one live event per key value (replaced ones are reclaimed by
// compaction). An event costs 32 bytes (its copy) per window (a window's ring is a power of two up to 2^16
// events, then chunks of 2^16: stage/event_ring.hpp), 8 more in a unique window, and 7 more in each
// spatial window's block index (14 while it is rebuilt; 9 and 18 once a name of 2^17 or more entered one of
// the index's windows), plus 4 bytes per block of 64 cells for the blocks'
// offsets (the zone's blocks and one layer of empty blocks around them, so that no probe of the paper's
// shape needs clipping at the zone's edge); a window holds at most 2^31 events (std::length_error beyond). A spatial probe of a sparse
// window (its events cover under a quarter of the zone's cells) keeps a cell filter, 1 bit per cell of the padded blocks (grids up to 2^30 cells).
// A query's matches waiting for its sink: at most sink_batch plus one arrival's (about 3.5 bytes a match at
// the paper's density: runs of 32-bit seqs, MatchView), whatever the tick's count.
//
// THREAD SAFETY: add_query, process_tick and the sinks run on one thread (the consumer). queue() is the
// multi-producer side and may be used from any thread concurrently with process_tick.

#include <array>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "swarmgrid/cep/detail/match_run.hpp"
#include "swarmgrid/cep/epl.hpp"
#include "swarmgrid/cep/event_queue.hpp"
#include "swarmgrid/cep/events.hpp"
#include "swarmgrid/cep/match.hpp"

namespace swarmgrid::cep {

// The cells the stage observes: x by y by z cells from the corner (x0, y0, z0). The corner may be negative:
// a stage can watch a margin around the flying zone, so that what approaches from outside is seen.
struct Zone {
  std::int32_t x = 1, y = 1, z = 1;
  std::int32_t x0 = 0, y0 = 0, z0 = 0;
  bool contains(std::int32_t px, std::int32_t py, std::int32_t pz) const noexcept {
    return px >= x0 && py >= y0 && pz >= z0 && px < x0 + x && py < y0 + y && pz < z0 + z;
  }
  std::uint64_t cells() const noexcept {
    return static_cast<std::uint64_t>(x) * static_cast<std::uint64_t>(y) * static_cast<std::uint64_t>(z);
  }
};

// The loop that scans a spatial window's index (src/stage/scan_dispatch.cpp): `best` is the fastest one the CPU has, checked
// at run time (avx512: AVX-512 F/BW/VL/VBMI2, 64 entries a step, and a vector filter of the hits;
// avx2: AVX2 with BMI1/BMI2, 32 entries a step for the short rows of an interior arrival (the paper's
// boxes), 8 for the others; portable: plain C++). The matches are the same whichever runs
// (tests/cep_differential_test.cpp runs every one the CPU has).
enum class ScanKernel : std::uint8_t { best, avx512, avx2, portable };
std::string_view to_string(ScanKernel k) noexcept;
// Whether this CPU (and this build) can run k; best and portable always can.
bool scan_kernel_supported(ScanKernel k) noexcept;

struct StageConfig {
  Zone zone;
  std::int64_t tick_ms = 50;           // the paper's time interval
  std::size_t queue_capacity = 1u << 22;
  // A kernel the CPU cannot run is refused by the constructor (std::invalid_argument naming it).
  ScanKernel scan = ScanKernel::best;
  // A query's matches are handed to its sink once it holds this many or more (the call carries them all:
  // whole arrivals, so at most sink_batch - 1 plus one arrival's matches); 0: one call per tick, with all
  // of them. 8,192 matches are 128 KB, which stay in the core's cache between the probes and the sink.
  std::size_t sink_batch = 8192;
  // The spatial indexes are rebuilt (each tick's merge of a window's survivors and arrivals) while the
  // arrivals are matched, in steps of this many index blocks (of 4x4x4 cells), each just ahead of the
  // blocks the next arrivals' probes read, so that those read entries the merge has just written, still in
  // the core's cache; 0: each index rebuilt whole before the tick's first arrival is matched. The matches
  // are the same either way. 256 blocks is about 6,000 entries at the paper's density. The merge runs in
  // whole slabs (a band's rows in one plane, band_rows below), so a step merges at least this many blocks
  // beyond those the next arrival's probes read, rounded up to whole slabs.
  std::size_t rebuild_chunk = 256;
  // The processing order's bands (step 3 above): the zone's block rows (along y) are taken this many at a
  // time, each band swept plane by plane (z), so that an arrival's probes, which read the planes beside its
  // own, find them written (merged) a band's plane earlier, not a whole plane of the zone: 16 rows of
  // blocks at 10^6 drones are ~380 KB of the index a plane, where a plane of the zone is 2.6 MB (more than
  // the core's L2). At least the zone's rows of blocks: one band, plane by plane over the whole zone.
  // 0: chosen from the zone (band_rows_of). The matches are the same whatever the bands; their emission
  // order follows the processing order.
  std::size_t band_rows = 0;
  // Names each stream admits, by stream (index: StreamType): an event whose name is not below its
  // stream's limit was never registered and is refused (unknown_names), so that no name makes the stage or
  // the sinks allocate for it (their per-name state is sized by the largest name admitted). Raised with
  // CepStage::set_name_limit as names are registered (Swarm::add_drone: each drone's).
  std::array<NameId, kStreamTypes> name_limit{kDefaultNameLimit, kDefaultNameLimit, kDefaultNameLimit};
  static constexpr NameId kDefaultNameLimit = NameId{1} << 24;
};

// The rows of blocks per band that a stage with this config orders its arrivals by (StageConfig::band_rows):
// band_rows itself if set, else 16 on a zone whose planes hold more than 4,096 blocks of 4x4x4 cells (at the
// paper's density a plane of the drone and bird windows' index is then over ~800 KB, beyond the core's L2:
// 10^6 drones' zone, 12,100 blocks a plane) and one band (SIZE_MAX) on smaller ones (10^5 drones' zone,
// 2,704 blocks a plane, whose index plane stays in the L2: bands only cost it the merge's restarts).
std::size_t band_rows_of(const StageConfig& config) noexcept;

struct StageCounters {
  std::uint64_t drained = 0;
  std::uint64_t admitted = 0;
  std::uint64_t late = 0;
  std::uint64_t early = 0;          // held back for a later tick
  std::uint64_t early_dropped = 0;
  std::uint64_t held = 0;           // early events waiting for their tick now
  std::uint64_t unknown_names = 0;  // a name at or above its stream's limit (StageConfig::name_limit)
  // drained = admitted + late + out_of_range + duplicates + unknown_names + early_dropped + held, always.
  std::uint64_t out_of_range = 0;
  std::uint64_t duplicates = 0;
  std::uint64_t matches = 0;        // over all queries
  // The same accounts per stream (index: StreamType): drained = admitted + rejected + held, for each,
  // where rejected is late + early_dropped + out_of_range + duplicates + unknown_names.
  std::array<std::uint64_t, 3> drained_of{}, admitted_of{}, rejected_of{}, held_of{};
};

// Where the stage's time goes: nanoseconds spent in each step of process_tick, summed over the ticks run
// (steady_clock, read 7 times a tick and twice per step of the index rebuild, StageConfig::rebuild_chunk:
// negligible beside a tick's work). For profiling scaling runs.
struct StagePhaseTimes {
  double drain_ns = 0;    // the queue's bulk dequeue (process_tick(t) only)
  double admit_ns = 0;    // admission rules and counters
  double order_ns = 0;    // the processing order
  double insert_ns = 0;   // expiry, room, every arrival into its windows' rings
  double index_ns = 0;    // the spatial windows' index rebuilds (also their steps between the arrivals' probes)
  double match_ns = 0;    // the probes and the matches written (general and spatial), the sinks' calls aside
  double sink_ns = 0;     // the sinks' calls (those made while matching, for full batches, included)
};

// Which events of a match must have arrived in the batch's tick (MatchBatch::arrived_matches): a, b, both.
// The arriving event always has; the other one is any event its window holds.
enum class Arrived : std::uint8_t { a, b, both };

// The matches of a batch whose events named by `need` arrived in the batch's tick, as a forward range of
// Match, decided from each match's seq without reading its other event: a sink that only wants what is
// there now (the prediction sinks: every drone and bird reports every tick, so its older reports are cells
// it has left) skips the rest (at the paper's density ~19 in 20 of a drone's matches) without their random
// reads.
class ArrivedMatches {
 public:
  class iterator {
   public:
    using value_type = Match;
    using difference_type = std::ptrdiff_t;
    using iterator_concept = std::forward_iterator_tag;
    iterator() = default;
    Match operator*() const noexcept { return c_.match(); }
    iterator& operator++() noexcept {
      step();
      skip();
      return *this;
    }
    iterator operator++(int) noexcept {
      iterator before = *this;
      ++*this;
      return before;
    }
    bool operator==(const iterator& o) const noexcept { return c_ == o.c_; }

   private:
    friend class ArrivedMatches;
    iterator(const unsigned char* at, const unsigned char* end, Arrived need) noexcept : c_{at, end}, need_(need) {
      load();
      skip();
    }
    static bool fresh(const detail::MatchRun& r, std::uint32_t seq) noexcept {
      return static_cast<std::int32_t>(seq - r.fresh_from) >= 0;  // MatchRun::fresh_from
    }
    // Whether the orientation in which the arriving event is the match's a (me_a) may yield a stale other event.
    bool stale_ok(bool me_a) const noexcept { return need_ == (me_a ? Arrived::a : Arrived::b); }
    // Whether the run r yields its stale seqs in some orientation. If it does, it yields every seq in some
    // orientation; if not, it yields exactly its fresh seqs (in both orientations, if mirrored).
    bool stale_wanted(const detail::MatchRun& r) const noexcept {
      if (r.flags & detail::MatchRun::kMirrored) return need_ != Arrived::both;
      return stale_ok((r.flags & detail::MatchRun::kFirst) != 0);
    }
    // The first k' >= k of the run r (header at `at`) whose seq is fresh, or r.count. A run's fresh seqs are
    // ~1 in 20 at the paper's density, so it tests 4 seqs a step: all four are stale iff the AND of their
    // differences from fresh_from has the sign bit set (each is negative as an int32), one branch per step
    // where a test per seq costs about a branch and a dozen instructions each (docs/cep-speed.md).
    static std::uint32_t next_fresh(const unsigned char* at, const detail::MatchRun& r, std::uint32_t k) noexcept {
      using detail::RunCursor;
      for (; k + 4 <= r.count; k += 4) {
        const std::uint32_t all = (RunCursor::seq_at(at, k) - r.fresh_from) & (RunCursor::seq_at(at, k + 1) - r.fresh_from) &
                                  (RunCursor::seq_at(at, k + 2) - r.fresh_from) & (RunCursor::seq_at(at, k + 3) - r.fresh_from);
        if ((all >> 31) == 0) break;  // one of the four is fresh
      }
      while (k < r.count && !fresh(r, RunCursor::seq_at(at, k))) ++k;
      return k;
    }
    // Whether the current position is yielded.
    bool accept() const noexcept {
      if (!c_.run.chunks) return true;
      if (fresh(c_.run, detail::RunCursor::seq_at(c_.at, c_.i))) return true;
      const bool me_a = (c_.run.flags & detail::MatchRun::kMirrored) ? !c_.second : (c_.run.flags & detail::MatchRun::kFirst) != 0;
      return stale_ok(me_a);
    }
    // Enters the run at c_.at. It asks for none of the run's events ahead (MatchView does): the events it
    // yields are this tick's reports, written to the rings during this tick and mostly still in the caches,
    // and a pass over each run's fresh seqs to prefetch them makes the prediction sinks about 2x slower
    // (docs/cep-speed.md).
    //
    // NOTE: GCC 12 at -O2 and above (-ffinite-loops) deletes a loop whose trip count it does not know and
    // whose only statement is __builtin_prefetch: a prefetch pass must have a fixed count or other work.
    void load() noexcept {
      if (c_.at == c_.end) return;
      skip_stale_ = c_.read_header() && !stale_wanted(c_.run);
    }
    void next_run() noexcept {
      c_.to_next_run();
      load();
    }
    // The next position, yielded or not (as MatchView's iterator advances).
    void step() noexcept {
      if (!c_.advance()) next_run();
    }
    // On to the first yielded position from here. In a run that yields only its fresh seqs, at a seq's first
    // orientation, it goes straight to the next fresh seq (next_fresh); otherwise one position at a time.
    void skip() noexcept {
      while (c_.at != c_.end) {
        if (skip_stale_ && !c_.second) {
          c_.i = next_fresh(c_.at, c_.run, c_.i);
          if (c_.i < c_.run.count) return;  // fresh: yielded in every orientation
          next_run();
          continue;
        }
        if (accept()) return;
        step();
      }
    }
    detail::RunCursor c_;
    bool skip_stale_ = false;  // the current run has a ring and yields only its fresh seqs (!stale_wanted(c_.run))
    Arrived need_ = Arrived::both;
  };

  ArrivedMatches(const unsigned char* begin, const unsigned char* end, Arrived need) noexcept : begin_(begin), end_(end), need_(need) {}
  iterator begin() const noexcept { return {begin_, end_, need_}; }
  iterator end() const noexcept { return {end_, end_, need_}; }

 private:
  const unsigned char* begin_;
  const unsigned char* end_;
  Arrived need_;
};

// A batch's matches as a forward range of Match (values, decoded from the runs as they are read). A match's
// other event is a random read of its window's ring (64 MB of drone events at 10^5 drones, beyond the
// core's caches), so the iterator asks for the event of the seq kAhead places ahead in the run as it
// advances, and when it enters a run for its first kAhead and the next run's first kAhead / 2 (a run holds
// ~8-15 seqs at the paper's density, so a run's first events would otherwise be asked for only as they are
// read): a sink that reads both events of every match runs faster so (Stage/PaperQueriesReadingSink,
// docs/cep-speed.md).
class MatchView {
 public:
  class iterator {
   public:
    using value_type = Match;
    using difference_type = std::ptrdiff_t;
    using iterator_concept = std::forward_iterator_tag;
    iterator() = default;
    Match operator*() const noexcept { return c_.match(); }
    iterator& operator++() noexcept {
      if (c_.advance()) {
        if (!c_.second && c_.i + kAhead < c_.run.count) prefetch(c_.i + kAhead);
        return *this;
      }
      c_.to_next_run();
      load();
      return *this;
    }
    iterator operator++(int) noexcept {
      iterator before = *this;
      ++*this;
      return before;
    }
    bool operator==(const iterator& o) const noexcept { return c_ == o.c_; }

   private:
    friend class MatchView;
    iterator(const unsigned char* at, const unsigned char* end) noexcept : c_{at, end} { load(); }
    // 12 ahead, and the next run's first 6: the fastest of the distances measured (docs/cep-speed.md).
    static constexpr std::uint32_t kAhead = 12;
    void load() noexcept {
      using detail::RunCursor;
      if (c_.at == c_.end || !c_.read_header()) return;
      for (std::uint32_t k = 0; k < kAhead && k < c_.run.count; ++k) prefetch(k);
      const unsigned char* const next = c_.at + detail::MatchRun::bytes(c_.run.count);
      if (next == c_.end) return;
      detail::MatchRun r;
      std::memcpy(&r, next, sizeof r);
      if (!r.chunks) return;
      for (std::uint32_t k = 0; k < kAhead / 2 && k < r.count; ++k) __builtin_prefetch(RunCursor::event_of(next, r, k));
    }
    // A hint only (no fault, no effect on what is read): the event of the run's k-th seq.
    void prefetch(std::uint32_t k) const noexcept { __builtin_prefetch(detail::RunCursor::event_of(c_.at, c_.run, k)); }
    detail::RunCursor c_;
  };

  MatchView() = default;
  // [begin, end): whole runs, as the stage writes them; size: the matches they hold.
  MatchView(const unsigned char* begin, const unsigned char* end, std::size_t size) noexcept : begin_(begin), end_(end), size_(size) {}
  iterator begin() const noexcept { return {begin_, end_}; }
  iterator end() const noexcept { return {end_, end_}; }
  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  // The same matches filtered by when their events arrived (ArrivedMatches).
  ArrivedMatches arrived(Arrived need) const noexcept { return {begin_, end_, need}; }

 private:
  const unsigned char* begin_ = nullptr;
  const unsigned char* end_ = nullptr;
  std::size_t size_ = 0;
};

class MatchBatch {
 public:
  MatchBatch(const Query& q, Tick tick, MatchView matches, bool first_of_tick = true, bool last_of_tick = true)
      : query_(&q), tick_(tick), matches_(matches), first_(first_of_tick), last_(last_of_tick) {}
  Tick tick() const noexcept { return tick_; }
  // This call is the tick's first (last) for this query: a tick's matches are the union of its calls, in
  // order, from first_of_tick() to last_of_tick() (StageConfig::sink_batch).
  bool first_of_tick() const noexcept { return first_; }
  bool last_of_tick() const noexcept { return last_; }
  // The matches, in emission order: `for (const Match& m : batch.matches())`.
  const MatchView& matches() const noexcept { return matches_; }
  // The matches whose events named by `need` arrived in this tick, in emission order (ArrivedMatches):
  // `for (const Match& m : batch.arrived_matches(Arrived::both))`.
  ArrivedMatches arrived_matches(Arrived need) const noexcept { return matches_.arrived(need); }
  std::size_t size() const noexcept { return matches_.size(); }
  const Query& query() const noexcept { return *query_; }
  // The value of select item `column` (in select-list order) for match m.
  std::int64_t value(const Match& m, std::size_t column) const noexcept;
  // Index of the select item named `name` (its `as` alias); throws std::out_of_range naming it if none.
  std::size_t column(std::string_view name) const;

 private:
  const Query* query_;
  Tick tick_;
  MatchView matches_;
  bool first_, last_;
};

using Sink = std::function<void(const MatchBatch&)>;
using QueryId = std::uint32_t;

enum class PlanKind : std::uint8_t { spatial, general };

struct QueryPlan {
  PlanKind kind = PlanKind::general;
  std::size_t offsets = 0;          // spatial: cells probed per arriving event and orientation
  std::string description;          // one line for humans
  // Spatial: the queries one of whose scans runs with one of this query's as one PAIRED SCAN (the two
  // windows share one block index and the two probes read the same rows, e.g. a drone's Listing 1 and
  // Listing 3 probes: each row is read once for both). Kept up to date as queries are added.
  std::vector<QueryId> paired_with;
  // Spatial: the largest distance (L-inf, in cells, per axis) between the two events of a match, what
  // a shard's halo must cover (ShardPlan, shards.hpp); -1: unbounded (a general plan).
  std::int32_t reach = -1;
};

class CepStage {
 public:
  explicit CepStage(const StageConfig& config);  // throws std::invalid_argument for a bad zone, tick or kernel
  ~CepStage();
  CepStage(const CepStage&) = delete;
  CepStage& operator=(const CepStage&) = delete;

  // Compiles q and registers sink for its matches. Throws EplError (pointing into q's text) for a query the
  // stage cannot run: more than two streams, a window shorter than one tick.
  QueryId add_query(Query q, Sink sink);
  // The names stream s admits from now on: those below `limit` (StageConfig::name_limit). Between ticks.
  void set_name_limit(StreamType s, NameId limit) noexcept;
  const QueryPlan& plan(QueryId id) const;
  const Query& query(QueryId id) const;

  // The multi-producer ingest.
  EventQueue& queue() noexcept;

  // Runs tick t (see the file comment). Ticks must increase by one per call after the first.
  void process_tick(Tick t);
  // Runs tick t on these events instead of the queue's (the same admission, order and matching).
  void process_tick(Tick t, std::span<const Event> events);

  const StageCounters& counters() const noexcept;
  const StagePhaseTimes& phase_times() const noexcept;
  // Events held by all windows now (what the MEMORY paragraph bounds).
  std::size_t window_events() const noexcept;
  // The scan kernel this stage runs (config.scan, with best resolved).
  ScanKernel scan_kernel() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The paper's three queries (Listings 1-3, without the stray comma before `from`), as shipped in
// cep/queries/*.epl; the text is compiled into the library so that a program needs no data files.
std::string_view paper_query_text(int listing);  // 1, 2 or 3

}  // namespace swarmgrid::cep
