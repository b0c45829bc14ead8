// The stage's state (CepStage::Impl) and the functions of its tick, whose definitions are split by concern:
// the tick itself (stage.cpp: run_tick, arrive, deliver), the queries' tasks (tasks.cpp), admission
// (admission.cpp), and the general and residual probes (general_probes.cpp). Included by those files only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "stage/match_buffer.hpp"
#include "stage/processing_order.hpp"
#include "stage/probe_args.hpp"
#include "stage/query_plan.hpp"
#include "stage/scan_dispatch.hpp"
#include "stage/window_index.hpp"
#include "stage/window_store.hpp"
#include "swarmgrid/cep/event_queue.hpp"
#include "swarmgrid/cep/stage.hpp"

namespace swarmgrid::cep {

using namespace internal;  // the stage's parts (this header is the stage's own, never a user's)

struct CepStage::Impl {
  StageConfig config;
  EventQueue queue;
  StageCounters counters;
  StagePhaseTimes phases;
  std::vector<std::unique_ptr<WindowStore>> stores;
  std::vector<std::unique_ptr<CompiledQuery>> queries;
  std::vector<std::size_t> stores_by_stream[kStreamTypes];
  // What an arrival of each stream does: one task per (query, orientation) over it, in query order,
  // resolved when a query is added so that an arrival does not walk the queries' structures (arrive()).
  // Kind::pair: two scans of windows sharing an index with the same rows (the task and its partner), run
  // as one paired scan where the arrival allows it (interior, neither window's cell filter active), else
  // one after the other.
  struct Task {
    enum class Kind : std::uint8_t { one_stream, general, scan, residual, pair };
    Kind kind;
    bool self;           // the other window is over my stream (a self-join): my own copy is a candidate
    bool last_of_query;  // the query's last task for this stream: its buffer may be handed over after it
    CompiledQuery* c;
    const Orientation* o;
    const WindowStore* mine;   // my window in the position I fill
    const WindowStore* other;  // the candidates' window
    ScanFn scan;               // Kind::scan and pair
    // Kind::scan and pair: the arrival's block b is interior (every row inside the padded grid) iff b[a] - lo[a] <=
    // span[a] in unsigned 32-bit arithmetic on each axis (lo = INT32_MIN, span = 0 when no block is interior).
    std::int32_t lo[3];
    std::uint32_t span[3];
    // Every arrival is interior: the rows reach at most kBlockPad blocks beyond the arrival's on each axis
    // (the paper's queries), and an arrival's block is inside the zone, which the padding surrounds.
    bool always_interior = false;
    std::uint32_t partner;  // Kind::pair: the second scan, partners[stream][partner]
    PairScanFn pair_scan;   // Kind::pair
    // What the k-th arrival of my stream this tick adds k to (set by begin_matching, once the tick's
    // arrivals are in the stores): my copy is mine->event(me_first + k); with self, my copy in the other
    // window is self_first + k; my horizon in the other window (horizon()) is horizon_first, plus k with
    // self (a window over my own stream).
    std::uint64_t me_first = 0, self_first = 0, horizon_first = 0;
    bool interior_at(const BlockPos& pos) const noexcept {
      if (always_interior) return true;
      return static_cast<std::uint32_t>(pos.b[0]) - static_cast<std::uint32_t>(lo[0]) <= span[0] &&
             static_cast<std::uint32_t>(pos.b[1]) - static_cast<std::uint32_t>(lo[1]) <= span[1] &&
             static_cast<std::uint32_t>(pos.b[2]) - static_cast<std::uint32_t>(lo[2]) <= span[2];
    }
  };
  std::vector<Task> plain_tasks[kStreamTypes];  // every query's tasks, unpaired (add_tasks)
  std::vector<Task> tasks[kStreamTypes];        // what arrivals run: plain_tasks with pairs joined (pair_tasks)
  std::vector<Task> partners[kStreamTypes];     // the pairs' second scans
  std::size_t stream_count[kStreamTypes] = {0, 0, 0};  // this tick's admitted events per stream (admit)
  std::vector<Event> drained;
  std::vector<Event> pending;         // early events, for later ticks
  std::vector<Event> admitted;
  // The indexes being rebuilt in steps this tick (run_tick), and the farthest block row (y) and plane (z) any
  // probe reads from its arrival's block (compile_query): the rebuild's halo (Slabs) and how many planes
  // ahead of an arrival the merge must be.
  std::vector<WindowStore*> rebuilding;
  std::int32_t halo = 0, reach_planes = 0;
  // Finishes the rebuilds on every way out of the tick (a sink that throws included), so that the indexes
  // start the next tick whole.
  struct FinishRebuilds {
    std::vector<WindowStore*>& stores;
    ~FinishRebuilds() {
      for (WindowStore* s : stores) s->finish_rebuild();
    }
  };
  std::vector<Tick> last_seen[kStreamTypes];  // tick + 1 at which each name was last admitted
  std::optional<Tick> last_tick;

  ScanKernel kernel;  // StageConfig::scan, best resolved for this CPU
  BlockGrid grid;     // the zone's index blocks, shared by every window
  Bands bands;        // the processing order's bands (StageConfig::band_rows)
  ProcessingOrder order{grid, bands};  // this tick's admitted events in processing order
  std::vector<std::uint32_t> found_seqs;   // a general or residual probe's kept seqs (low 32 bits), and
  std::size_t found_matches = 0;           // the matches they make (close_found)
  Tick tick_now = 0;                       // the tick being run
  double sink_in_match_ns = 0;             // this tick's sink calls made while matching

  explicit Impl(const StageConfig& c) : config(c), queue(c.queue_capacity), kernel(resolve(c.scan)), grid(c.zone), bands(grid, band_rows_of(c)) {
    if (c.zone.x <= 0 || c.zone.y <= 0 || c.zone.z <= 0) {
      throw std::invalid_argument("CEP stage: every side of the zone must be at least 1 cell");
    }
    if (c.tick_ms <= 0) throw std::invalid_argument("CEP stage: tick_ms must be positive");
  }

  std::size_t store_for(StreamType s, const WindowSpec& w);

  QueryId add(Query q, Sink sink);

  void add_tasks(CompiledQuery& c);

  static bool same_rows(const Orientation& a, const Orientation& b);

  // Whether t and u (t first in its stream's plain tasks) can run as one paired scan: both scans with short
  // rows, the same rows, of two different time windows that share an index or can (neither shares one
  // yet), on a vector kernel (AVX-512 or AVX2); u the only task of its query for the stream (so that its
  // query's runs keep their order when it runs at t's place), t of another query.
  bool can_pair(const Task& t, const Task& u, std::size_t stream) const;

  // The tasks arrivals run, from plain_tasks: scans that can run as one paired scan are joined (their
  // windows made to share an index: an index stays shared once it is), and every scan's function chosen
  // for its window (of a shared index or not).
  void pair_tasks();

  void run_tick(Tick t, std::span<const Event> incoming);

  // Hands q's buffered matches of this tick to its sink (last: the tick's final call) and empties the buffer.
  void deliver(CompiledQuery& q, bool last);

  // While matching: a query holding sink_batch matches or more hands them over (timed apart from matching).
  void deliver_if_full(CompiledQuery& q);

  // flatten: the admitted events' push_back inlined in the loop (a call per event otherwise).
  [[gnu::flatten]] void admit(Tick t, std::span<const Event> incoming);

  // Where the event being matched (the k-th arrival of its stream this tick) stands in store s: the store's
  // events with seq below this arrived before it or are it.
  std::uint64_t horizon(const WindowStore& s, StreamType mine, std::size_t k) const noexcept;

  // Each task's per-tick constants (Task::me_first ..), for the tick whose arrivals are now in the stores.
  void begin_matching();

  // e: read in order from `ordered`, not from its copy in a ring (written a whole tick's inserts ago, and
  // only its address is needed below); pos: its place in the grid.
  void arrive(const Event& e, const BlockPos& pos, std::size_t k);

  // One candidate found by a probe (general residual conditions): keeps its seq in the probe's run
  // (found_seqs, found_matches) if the conditions hold.
  void consider(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other, std::uint64_t seq,
                NameId name, bool itself);

  // Writes the probe's run from found_seqs (the general and the residual paths).
  void close_found(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other);

  // A spatial probe with conditions beyond the scan's (a unique window, or residual conditions other than
  // distinct names): each candidate in the rows is considered one by one.
  void probe_spatial(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, const BlockPos& pos,
                     std::uint64_t my_seq, std::uint64_t horizon);

  void probe_general(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, std::uint64_t my_seq,
                     std::uint64_t horizon);
};

}  // namespace swarmgrid::cep
