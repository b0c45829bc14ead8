// THE CEP STAGE: its tick (admit, order, insert, rebuild, match, deliver) and its public API. Each concept
// of the stage has a file of its own under stage/, in the namespace swarmgrid::cep::internal:
//
//   stage/isa.hpp               the instruction sets the kernels are compiled for (SWARMGRID_CEP_X86_SIMD)
//   stage/window_index.hpp      the spatial index: 4x4x4 blocks, the index's columns, the zone's block grid
//   stage/processing_order.*    the bands and slabs of the processing order, and the sort of a tick's events
//   stage/window_store.*        one window: its ring, expiry, unique keys, and its index's rebuild in steps
//   stage/rebuild_copy.hpp      the rebuild's vector copies of a block's survivors (AVX2, AVX-512)
//   stage/lanes.hpp             the lane tables and AVX2 lane helpers shared by the rebuild and the scans
//   stage/cell_cover.hpp        the cell filter in front of a probe of a sparse window
//   stage/match_buffer.hpp      a query's matches of one tick, as runs
//   stage/query_plan.*          a compiled query: where-clause analysis, orientations, the rows each probes
//   stage/row_run.hpp           one row of a probe as the scan reads it, clipped or interior
//   stage/probe_args.hpp        what a scan is given (ScanArgs) and what its filter needs
//   stage/scan_portable.hpp     the portable kernel: a row's hits and the filter, one entry a step
//   stage/short_rows.hpp        the short rows of an interior arrival, as the vector kernels read them
//   stage/scan_avx2.hpp         the AVX2 kernel
//   stage/scan_avx512.hpp       the AVX-512 kernel
//   stage/scan.hpp              a probe's scan for each kernel, and the paired scan of a shared index
//   stage/scan_dispatch.*       the scan an orientation runs, and the kernels this CPU runs
//
// The match runs the sinks read are include/swarmgrid/cep/detail/match_run.hpp.
#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <chrono>
#include <array>
#include <cassert>
#include <limits>
#include <optional>
#include <stdexcept>

#include "paper_queries.hpp"  // generated from cep/queries/*.epl
#include "stage/isa.hpp"
#include "stage/match_buffer.hpp"
#include "stage/processing_order.hpp"
#include "stage/probe_args.hpp"
#include "stage/query_plan.hpp"
#include "stage/row_run.hpp"
#include "stage/scan_dispatch.hpp"
#include "stage/window_index.hpp"
#include "stage/window_store.hpp"

namespace swarmgrid::cep {

std::string_view paper_query_text(int listing) {
  switch (listing) {
    case 1: return detail::kPaperQuery1;
    case 2: return detail::kPaperQuery2;
    case 3: return detail::kPaperQuery3;
    default: throw std::out_of_range("the paper has listings 1, 2 and 3, not " + std::to_string(listing));
  }
}

std::int64_t MatchBatch::value(const Match& m, std::size_t column) const noexcept {
  const Event* tuple[2] = {m.a, m.b};
  return evaluate(*query_, query_->select[column].expr, tuple);
}

std::size_t MatchBatch::column(std::string_view name) const {
  for (std::size_t i = 0; i < query_->select.size(); ++i) {
    if (query_->select[i].name == name) return i;
  }
  throw std::out_of_range("query " + query_->file + " has no select item named '" + std::string(name) + "'");
}

using namespace internal;

namespace {

// Adds the time since the last lap (or construction) to a phase's total.
class Stopwatch {
 public:
  void lap(double& total) noexcept {
    const auto now = std::chrono::steady_clock::now();
    total += std::chrono::duration<double, std::nano>(now - last_).count();
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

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

  std::size_t store_for(StreamType s, const WindowSpec& w) {
    for (std::size_t i = 0; i < stores.size(); ++i) {
      if (stores[i]->stream() == s && stores[i]->spec() == w) return i;
    }
    stores.push_back(std::make_unique<WindowStore>(s, w, ticks_of(w, config.tick_ms), config.zone));
    stores_by_stream[static_cast<std::size_t>(s)].push_back(stores.size() - 1);
    return stores.size() - 1;
  }

  QueryId add(Query q, Sink sink) {
    if (q.streams.size() > 2) {
      q.fail(q.streams[2].pos, "joins of more than two streams are not supported by this stage");
    }
    for (const auto& s : q.streams) {
      if (s.window.kind == WindowKind::time && s.window.duration_ms < config.tick_ms) {
        q.fail(s.pos, "the window is shorter than one tick (" + std::to_string(config.tick_ms) + " ms)");
      }
    }
    auto c = std::make_unique<CompiledQuery>();
    c->sink = std::move(sink);
    for (std::size_t i = 0; i < q.streams.size(); ++i) c->store[i] = store_for(q.streams[i].stream, q.streams[i].window);
    c->query = std::move(q);
    c->id = static_cast<QueryId>(queries.size());
    compile_query(*c, grid, halo, reach_planes);
    if (c->plan.kind == PlanKind::spatial) {
      for (std::size_t store : c->store) stores[store]->make_spatial();
    }
    queries.push_back(std::move(c));
    const auto id = static_cast<QueryId>(queries.size() - 1);
    add_tasks(*queries.back());
    return id;
  }

  void add_tasks(CompiledQuery& c) {
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      auto& list = plain_tasks[s];
      const std::size_t before = list.size();
      for (const Orientation& o : c.by_stream[s]) {
        Task t{};
        t.c = &c;
        t.o = &o;
        t.mine = stores[c.store[o.arrive]].get();
        t.other = stores[o.other_store].get();
        t.self = t.other->stream() == static_cast<StreamType>(s);
        if (c.query.streams.size() == 1) {
          t.kind = Task::Kind::one_stream;
        } else if (c.plan.kind != PlanKind::spatial) {
          t.kind = Task::Kind::general;
        } else if (!t.other->unique() && (c.residual_is_distinct_names || c.residual.empty())) {
          t.kind = Task::Kind::scan;  // its scan function: pair_tasks()
          const std::int32_t blocks[3] = {grid.bx, grid.by, grid.bz};
          for (int a = 0; a < 3; ++a) {
            // interior: b + reach_lo >= 0 and b + reach_hi < blocks, i.e. b in [-reach_lo, blocks - 1 - reach_hi]
            const std::int64_t lo = -static_cast<std::int64_t>(o.reach_lo[a]);
            const std::int64_t hi = static_cast<std::int64_t>(blocks[a]) - 1 - o.reach_hi[a];
            t.lo[a] = static_cast<std::int32_t>(lo);
            // An empty range: no b passes (b - lo as unsigned is at most 2^31 + blocks < the span below).
            t.span[a] = hi >= lo ? static_cast<std::uint32_t>(hi - lo) : 0u;
            if (hi < lo) t.lo[a] = std::numeric_limits<std::int32_t>::min();
          }
          t.always_interior = std::all_of(std::begin(o.reach_lo), std::end(o.reach_lo), [](std::int32_t r) { return r >= -kBlockPad; }) &&
                              std::all_of(std::begin(o.reach_hi), std::end(o.reach_hi), [](std::int32_t r) { return r <= kBlockPad; });
        } else {
          t.kind = Task::Kind::residual;
        }
        list.push_back(t);
      }
      if (list.size() > before) list.back().last_of_query = true;
    }
    pair_tasks();
  }

  static bool same_rows(const Orientation& a, const Orientation& b) {
    if (a.probes.size() != b.probes.size() || !std::equal(std::begin(a.probe_start), std::end(a.probe_start), std::begin(b.probe_start))) {
      return false;
    }
    for (std::size_t i = 0; i < a.probes.size(); ++i) {
      const RowProbe &x = a.probes[i], &y = b.probes[i];
      if (x.dbx != y.dbx || x.dby != y.dby || x.dbz != y.dbz || x.len != y.len || x.delta != y.delta ||
          !std::equal(std::begin(x.mask), std::end(x.mask), std::begin(y.mask))) {
        return false;
      }
    }
    return true;
  }

  // Whether t and u (t first in its stream's plain tasks) can run as one paired scan: both scans with short
  // rows, the same rows, of two different time windows that share an index or can (neither shares one
  // yet), on a vector kernel (AVX-512 or AVX2); u the only task of its query for the stream (so that its
  // query's runs keep their order when it runs at t's place), t of another query.
  bool can_pair(const Task& t, const Task& u, std::size_t stream) const {
    if (kernel == ScanKernel::portable || t.kind != Task::Kind::scan || u.kind != Task::Kind::scan || t.c == u.c ||
        t.other == u.other || !t.o->short_rows || !u.o->short_rows || !same_rows(*t.o, *u.o)) {
      return false;
    }
    const bool time_windows = t.other->spec().kind == WindowKind::time && u.other->spec().kind == WindowKind::time;
    const bool shareable = t.other->partner() == u.other || (!t.other->shared() && !u.other->shared());
    const auto of_u = std::count_if(plain_tasks[stream].begin(), plain_tasks[stream].end(), [&](const Task& v) { return v.c == u.c; });
    return time_windows && shareable && of_u == 1;
  }

  // The tasks arrivals run, from plain_tasks: scans that can run as one paired scan are joined (their
  // windows made to share an index: an index stays shared once it is), and every scan's function chosen
  // for its window (of a shared index or not).
  void pair_tasks() {
    constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();
    std::vector<std::size_t> second_of[kStreamTypes];  // per plain task: the plain task paired after it, or kNone
    for (auto& q : queries) q->plan.paired_with.clear();
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      const auto& plain = plain_tasks[s];
      second_of[s].assign(plain.size(), kNone);
      std::vector<bool> taken(plain.size(), false);
      for (std::size_t i = 0; i < plain.size(); ++i) {
        for (std::size_t j = i + 1; j < plain.size() && !taken[i]; ++j) {
          if (taken[j] || !can_pair(plain[i], plain[j], s)) continue;
          if (!plain[i].other->shared()) stores[plain[i].o->other_store]->share_index(*stores[plain[j].o->other_store]);
          second_of[s][i] = j;
          taken[i] = taken[j] = true;
          for (auto [x, y] : {std::pair{&plain[i], &plain[j]}, std::pair{&plain[j], &plain[i]}}) {
            auto& with = x->c->plan.paired_with;
            if (std::find(with.begin(), with.end(), y->c->id) == with.end()) with.push_back(y->c->id);
          }
        }
      }
    }
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      tasks[s].clear();
      partners[s].clear();
      std::vector<Task> plain = plain_tasks[s];
      for (Task& t : plain) {
        if (t.kind == Task::Kind::scan) t.scan = scan_for(t.o->mirrored, t.c->residual_is_distinct_names, t.other->shared(), kernel);
      }
      std::vector<bool> second(plain.size(), false);
      for (std::size_t j : second_of[s]) {
        if (j != kNone) second[j] = true;
      }
      for (std::size_t i = 0; i < plain.size(); ++i) {
        if (second[i]) continue;
        Task t = plain[i];
        if (const std::size_t j = second_of[s][i]; j != kNone) {
          const Task& u = plain[j];
          t.kind = Task::Kind::pair;
          t.partner = static_cast<std::uint32_t>(partners[s].size());
#if SWARMGRID_CEP_X86_SIMD
          t.pair_scan = pair_scan_for(t.o->mirrored, t.c->residual_is_distinct_names, u.o->mirrored, u.c->residual_is_distinct_names, kernel);
#endif
          partners[s].push_back(u);
        }
        tasks[s].push_back(t);
      }
    }
  }

  void run_tick(Tick t, std::span<const Event> incoming) {
    if (last_tick && t <= *last_tick) {
      throw std::invalid_argument("CEP stage: tick " + std::to_string(t) + " after tick " + std::to_string(*last_tick) +
                                  " (ticks must increase)");
    }
    last_tick = t;
    Stopwatch watch;
    counters.drained += incoming.size();
    admit(t, incoming);
    watch.lap(phases.admit_ns);
    order.sort(admitted, stream_count);
    const BigVector<Event>& ordered = order.events();
    watch.lap(phases.order_ns);
    for (std::size_t s = 0; s < stores.size(); ++s) stores[s]->expire(t);
    // Reserve room for this tick's arrivals so that no slot moves while matches point into the windows.
    for (auto& store : stores) store->reserve(stream_count[static_cast<std::size_t>(store->stream())]);
    for (auto& q : queries) {
      q->batch.clear();
      q->delivered = false;
    }
    tick_now = t;
    sink_in_match_ns = 0;
    // Every arrival enters its stores in processing order, then the indexes are rebuilt, then each arrival
    // is matched against what arrived before it (its horizon; see the spatial index's comment).
    for (const Event& e : ordered) {
      for (std::size_t store : stores_by_stream[static_cast<std::size_t>(e.type)]) stores[store]->insert(e);
    }
    watch.lap(phases.insert_ns);
    // THE INDEXES ARE REBUILT WHILE THE ARRIVALS ARE MATCHED (WindowStore::begin_rebuild), slab by slab
    // (Slabs: a band's rows in one plane, and the next band's first `halo` rows): before an arrival in band
    // k and plane z is matched, every index is merged for the slabs [0, u) with u > k * bz + z +
    // reach_planes (clipped to the band's last plane), so the rows of its probes are the new index's: its
    // band's through the planes it reads, every earlier band's whole. Arrivals come in the processing
    // order (ProcessingOrder: band, plane, row, block), so u only grows. A step merges at least rebuild_chunk
    // blocks beyond the slab needed (whole slabs). A row's entries are then read a little after the merge
    // wrote them, while they are still in the core's cache. rebuild_chunk = 0: each index merged whole
    // before any arrival is matched. The cell filters (cover.update) read the rings, not the indexes.
    const Slabs slabs{&bands, halo};
    rebuilding.clear();
    for (auto& store : stores) {
      if (store->begin_rebuild(copy_kernel_for(kernel), slabs)) rebuilding.push_back(store.get());
    }
    if (config.rebuild_chunk == 0) {
      for (WindowStore* store : rebuilding) store->finish_rebuild();
      rebuilding.clear();
    }
    FinishRebuilds finish{rebuilding};  // whatever happens below, the indexes end the tick whole
    for (auto& q : queries) {
      if (q->plan.kind != PlanKind::spatial) continue;
      for (auto& list : q->by_stream) {
        for (Orientation& o : list) o.cover.update(*stores[o.other_store], grid, o.back);
      }
    }
    const std::uint64_t all_slabs = slabs.count();
    // Slabs beyond the one needed that a step also merges: rebuild_chunk blocks, in whole slabs.
    const std::uint64_t slab_blocks = static_cast<std::uint64_t>(bands.rows) * static_cast<std::uint64_t>(grid.bx);
    const std::uint64_t ahead = config.rebuild_chunk > slab_blocks ? (config.rebuild_chunk + slab_blocks - 1) / slab_blocks - 1 : 0;
    std::uint64_t upto = 0;  // every rebuilding index is merged for slabs [0, upto)
    auto rebuild_upto = [&](std::uint64_t u) {
      for (WindowStore* store : rebuilding) store->rebuild_upto(u);
      upto = u;
    };
    if (rebuilding.empty()) upto = all_slabs;
    watch.lap(phases.index_ns);
    begin_matching();
    const std::size_t arrivals = ordered.size();
    const std::int32_t last_plane = grid.bz - 1;
    std::size_t arrived[kStreamTypes] = {0, 0, 0};  // per stream: the arrival's place in its stream's order
    for (std::size_t i = 0; i < arrivals; ++i) {
      const Event& e = ordered[i];
      const BlockPos pos = grid.position(e);
      // The slabs this arrival's probes read: through its band's plane z + reach_planes.
      const std::uint64_t need = bands.slab(pos.b[1], std::min(last_plane, pos.b[2] + reach_planes)) + 1;
      if (need > upto) [[unlikely]] {
        watch.lap(phases.match_ns);
        rebuild_upto(std::min(all_slabs, need + ahead));
        watch.lap(phases.index_ns);
      }
      assert(std::all_of(rebuilding.begin(), rebuilding.end(), [&](const WindowStore* store) {
        return store->rebuilt_upto() >= need;  // begin_rebuild's INVARIANT
      }));
      arrive(e, pos, arrived[static_cast<std::size_t>(e.type)]++);
    }
    watch.lap(phases.match_ns);
    for (WindowStore* store : rebuilding) store->finish_rebuild();
    watch.lap(phases.index_ns);
    phases.match_ns -= sink_in_match_ns;
    phases.sink_ns += sink_in_match_ns;
    for (auto& q : queries) deliver(*q, true);
    watch.lap(phases.sink_ns);
  }

  // Hands q's buffered matches of this tick to its sink (last: the tick's final call) and empties the buffer.
  void deliver(CompiledQuery& q, bool last) {
    counters.matches += q.batch.size();
    if (q.sink) q.sink(MatchBatch(q.query, tick_now, q.batch.view(), !q.delivered, last));
    q.delivered = true;
    q.batch.clear();
  }

  // While matching: a query holding sink_batch matches or more hands them over (timed apart from matching).
  void deliver_if_full(CompiledQuery& q) {
    if (config.sink_batch == 0 || q.batch.size() < config.sink_batch) return;
    const auto begin = std::chrono::steady_clock::now();
    deliver(q, false);
    sink_in_match_ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - begin).count();
  }

  // flatten: the admitted events' push_back inlined in the loop (a call per event otherwise).
  [[gnu::flatten]] void admit(Tick t, std::span<const Event> incoming) {
    admitted.clear();
    for (std::size_t s = 0; s < kStreamTypes; ++s) stream_count[s] = 0;
    // Early events held from earlier ticks whose tick has come.
    std::vector<Event> still_pending;
    bool held_back_before = false;  // true while re-considering events held from an earlier tick
    auto consider = [&](const Event& e) __attribute__((always_inline)) {  // inlined in both loops: a call per event cost ~23 instructions
      if (e.tick < t) {
        ++counters.late;
        return;
      }
      if (e.tick > t) {
        if (still_pending.size() + 1 > config.queue_capacity) {
          ++counters.early_dropped;
        } else {
          if (!held_back_before) ++counters.early;
          still_pending.push_back(e);
        }
        return;
      }
      if (!config.zone.contains(e.x, e.y, e.z)) {
        ++counters.out_of_range;
        return;
      }
      auto& seen = last_seen[static_cast<std::size_t>(e.type)];
      if (e.name >= seen.size()) seen.resize(std::max<std::size_t>(e.name + 1, seen.size() * 2), 0);
      Tick& mark = seen[e.name];
      // A static obstacle is reported once, ever; the others once per tick.
      const bool duplicate = e.type == StreamType::SObsEvent ? mark != 0 : mark == t + 1;
      if (duplicate) {
        ++counters.duplicates;
        return;
      }
      mark = t + 1;
      ++counters.admitted;
      ++stream_count[static_cast<std::size_t>(e.type)];
      admitted.push_back(e);
    };
    std::vector<Event> held;
    held.swap(pending);
    held_back_before = true;
    for (const Event& e : held) consider(e);
    held_back_before = false;
    for (const Event& e : incoming) consider(e);
    pending.swap(still_pending);
    counters.held = pending.size();
  }

  // events with seq below this arrived before it or are it.
  std::uint64_t horizon(const WindowStore& s, StreamType mine, std::size_t k) const noexcept {
    if (s.stream() == mine) return s.tick_first() + k + 1;
    return stream_order(s.stream()) < stream_order(mine) ? s.head() : s.tick_first();
  }

  // Each task's per-tick constants (Task::me_first ..), for the tick whose arrivals are now in the stores.
  void begin_matching() {
    for (std::size_t s = 0; s < kStreamTypes; ++s) {
      const auto mine = static_cast<StreamType>(s);
      for (auto* list : {&tasks[s], &partners[s]}) {
        for (Task& t : *list) {
          t.me_first = t.mine->tick_first();
          t.self_first = t.other->tick_first();
          t.horizon_first = horizon(*t.other, mine, 0);
        }
      }
    }
  }

  // e: read in order from `ordered`, not from its copy in a ring (written a whole tick's inserts ago, and
  // only its address is needed below); pos: its place in the grid.
  void arrive(const Event& e, const BlockPos& pos, std::size_t k) {
    const auto s = static_cast<std::size_t>(e.type);
    // A scan task's arguments for this arrival.
    // rows: the probe's rows are looked up (not for a paired scan's second probe, which reads the first's).
    auto args_of = [&](const Task& t, bool interior, bool rows = true) {
      const Orientation& o = *t.o;
      // My own copy in the other window, if that window is over my stream (a self-join): the candidate
      // that is this very event.
      const std::uint64_t my_seq = t.self ? t.self_first + k : kNotInStore;
      const RowProbe *first = nullptr, *last = nullptr;
      if (rows) {
        first = o.probes.data() + o.probe_start[pos.cell];
        last = o.probes.data() + o.probe_start[pos.cell + 1];
      }
      return ScanArgs{&t.c->batch, &o, &t.mine->event(t.me_first + k), e.name, my_seq, t.horizon_first + (t.self ? k : 0), t.other,
                      first, last, &pos, interior};
    };
    auto scan = [&](const Task& t) {
      if (t.o->cover.active() && !t.o->cover.may_find(pos)) return;  // nothing within reach
      t.scan(args_of(t, t.interior_at(pos)));
    };
    for (const Task& t : tasks[s]) {
      CompiledQuery& c = *t.c;
      const Orientation& o = *t.o;
      switch (t.kind) {
        case Task::Kind::scan: scan(t); break;
        case Task::Kind::pair: {
          const Task& u = partners[s][t.partner];
          if (t.interior_at(pos) && !o.cover.active() && !u.o->cover.active()) {
            t.pair_scan(args_of(t, true), args_of(u, true, false));
          } else {
            scan(t);
            scan(u);
          }
          if (u.last_of_query) deliver_if_full(*u.c);
          break;
        }
        case Task::Kind::residual: {
          if (o.cover.active() && !o.cover.may_find(pos)) break;
          const ScanArgs a = args_of(t, false);
          probe_spatial(c, o, *t.other, *a.me, pos, a.my_seq, a.horizon);
          break;
        }
        case Task::Kind::general: {
          const ScanArgs a = args_of(t, false);
          probe_general(c, o, *t.other, *a.me, a.my_seq, a.horizon);
          break;
        }
        case Task::Kind::one_stream: {
          const Event& me = t.mine->event(t.me_first + k);
          const Event* tuple[2] = {&me, nullptr};
          if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) {
            c.batch.open(1);
            c.batch.close(&me, nullptr, 0, MatchBuffer::Run::kFirst, 1, 1, 0);
          }
          break;
        }
      }
      if (t.last_of_query) deliver_if_full(c);
    }
  }

  // One candidate found by a probe (general residual conditions): keeps its seq in the probe's run
  // (found_seqs, found_matches) if the conditions hold.
  void consider(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other, std::uint64_t seq,
                NameId name, bool itself) {
    if (o.skip_self && itself) return;
    const Event* found = &other.event(seq);
    if (c.residual_is_distinct_names) {
      if (name == me.name) return;
    } else if (!c.residual.empty()) {
      const Event* tuple[2] = {o.arrive == 0 ? &me : found, o.arrive == 0 ? found : &me};
      for (std::int32_t r : c.residual) {
        if (evaluate(c.query, r, tuple) == 0) return;
      }
    }
    found_seqs.push_back(static_cast<std::uint32_t>(seq));
    found_matches += o.mirrored && !itself ? 2 : 1;
  }

  // Writes the probe's run from found_seqs (the general and the residual paths).
  void close_found(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other) {
    std::uint32_t* const out = c.batch.open(found_seqs.size());
    std::copy(found_seqs.begin(), found_seqs.end(), out);
    c.batch.close(&me, other.events_data(), other.mask(), o.run_flags(), found_seqs.size(), found_matches, other.tick_first());
    found_seqs.clear();
    found_matches = 0;
  }

  // A spatial probe with conditions beyond the scan's (a unique window, or residual conditions other than
  // distinct names): each candidate in the rows is considered one by one.
  void probe_spatial(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, const BlockPos& pos,
                     std::uint64_t my_seq, std::uint64_t horizon) {
    const RowProbe* first = o.probes.data() + o.probe_start[pos.cell];
    const RowProbe* last = o.probes.data() + o.probe_start[pos.cell + 1];
    const IndexColumns& all = other.entries();
    const std::uint32_t* const start = other.block_start();
    RowRun run;
    for (const RowProbe* probe = first; probe != last; ++probe) {
      if (!row_run(*probe, pos, grid, start, run)) continue;
      for (std::size_t i = run.first; i < run.end; ++i) {
        const BlockEntry cand = all.get(i);
        const unsigned in_row = static_cast<unsigned>(i >= run.split[0]) + static_cast<unsigned>(i >= run.split[1]) +
                                static_cast<unsigned>(i >= run.split[2]);
        // The cell's bits 6-7: the entry's window in a shared index (share_index).
        if ((cand.cell >> 6) != other.tag() || !((run.mask[in_row] >> (cand.cell & 63)) & 1u)) continue;
        const std::uint64_t seq = other.seq_of(cand.seq);
        if (seq >= horizon) continue;
        if (other.unique() && other.replaced_by(seq) < horizon) continue;  // replaced before I arrived
        consider(c, o, me, other, seq, cand.name, seq == my_seq);
      }
    }
    close_found(c, o, me, other);
  }

  void probe_general(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, std::uint64_t my_seq,
                     std::uint64_t horizon) {
    for (std::uint64_t s = other.tail(); s < horizon; ++s) {
      if (other.unique() && other.replaced_by(s) < horizon) continue;  // replaced before I arrived
      if (o.skip_self && s == my_seq) continue;
      const Event* tuple[2] = {o.arrive == 0 ? &me : &other.event(s), o.arrive == 0 ? &other.event(s) : &me};
      if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) {
        found_seqs.push_back(static_cast<std::uint32_t>(s));
        ++found_matches;
      }
    }
    close_found(c, o, me, other);
  }
};

CepStage::CepStage(const StageConfig& config) : impl_(std::make_unique<Impl>(config)) {}
CepStage::~CepStage() = default;
QueryId CepStage::add_query(Query q, Sink sink) { return impl_->add(std::move(q), std::move(sink)); }
const QueryPlan& CepStage::plan(QueryId id) const { return impl_->queries.at(id)->plan; }
const Query& CepStage::query(QueryId id) const { return impl_->queries.at(id)->query; }
EventQueue& CepStage::queue() noexcept { return impl_->queue; }


void CepStage::process_tick(Tick t) {
  Stopwatch watch;
  impl_->drained.clear();
  impl_->queue.drain(impl_->drained);
  watch.lap(impl_->phases.drain_ns);
  impl_->run_tick(t, impl_->drained);
}

void CepStage::process_tick(Tick t, std::span<const Event> events) { impl_->run_tick(t, events); }

const StageCounters& CepStage::counters() const noexcept { return impl_->counters; }
const StagePhaseTimes& CepStage::phase_times() const noexcept { return impl_->phases; }

ScanKernel CepStage::scan_kernel() const noexcept { return impl_->kernel; }

std::size_t CepStage::window_events() const noexcept {
  std::size_t n = 0;
  for (const auto& s : impl_->stores) n += s->live();
  return n;
}

}  // namespace swarmgrid::cep
