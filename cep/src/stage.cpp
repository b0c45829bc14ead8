// THE CEP STAGE: its tick (admit, order, insert, rebuild, match, deliver) and its public API. Each concept
// of the stage has a file of its own under stage/, in the namespace swarmgrid::cep::internal:
//
//   stage/stage_impl.hpp        the stage's state (CepStage::Impl), whose functions these files define:
//   stage/tasks.cpp               the queries compiled into the tasks an arrival runs, the paired scans
//   stage/admission.cpp           admission: late, early, out of range, duplicate, admitted
//   stage/general_probes.cpp      the residual and general probes, candidate by candidate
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
#include "stage/row_run.hpp"
#include "stage/stage_impl.hpp"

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

void CepStage::Impl::run_tick(Tick t, std::span<const Event> incoming) {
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

void CepStage::Impl::deliver(CompiledQuery& q, bool last) {
  counters.matches += q.batch.size();
  if (q.sink) q.sink(MatchBatch(q.query, tick_now, q.batch.view(), !q.delivered, last));
  q.delivered = true;
  q.batch.clear();
}

void CepStage::Impl::deliver_if_full(CompiledQuery& q) {
  if (config.sink_batch == 0 || q.batch.size() < config.sink_batch) return;
  const auto begin = std::chrono::steady_clock::now();
  deliver(q, false);
  sink_in_match_ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - begin).count();
}

std::uint64_t CepStage::Impl::horizon(const WindowStore& s, StreamType mine, std::size_t k) const noexcept {
  if (s.stream() == mine) return s.tick_first() + k + 1;
  return stream_order(s.stream()) < stream_order(mine) ? s.head() : s.tick_first();
}

void CepStage::Impl::begin_matching() {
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

void CepStage::Impl::arrive(const Event& e, const BlockPos& pos, std::size_t k) {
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
          c.batch.close(&me, nullptr, MatchBuffer::Run::kFirst, 1, 1, 0);
        }
        break;
      }
    }
    if (t.last_of_query) deliver_if_full(c);
  }
}


CepStage::CepStage(const StageConfig& config) : impl_(std::make_unique<Impl>(config)) {}
CepStage::~CepStage() = default;
QueryId CepStage::add_query(Query q, Sink sink) { return impl_->add(std::move(q), std::move(sink)); }
void CepStage::set_name_limit(StreamType s, NameId limit) noexcept { impl_->config.name_limit[static_cast<std::size_t>(s)] = limit; }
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
