// The queries' tasks (stage_impl.hpp): each query compiled and its windows found or made (add), the tasks
// an arrival of each stream runs (add_tasks), and the scans that can run as one paired scan joined, their
// windows made to share an index (pair_tasks).
#include <algorithm>
#include <limits>
#include <string>
#include <utility>

#include "stage/stage_impl.hpp"

namespace swarmgrid::cep {

std::size_t CepStage::Impl::store_for(StreamType s, const WindowSpec& w) {
  for (std::size_t i = 0; i < stores.size(); ++i) {
    if (stores[i]->stream() == s && stores[i]->spec() == w) return i;
  }
  stores.push_back(std::make_unique<WindowStore>(s, w, ticks_of(w, config.tick_ms), config.zone));
  stores_by_stream[static_cast<std::size_t>(s)].push_back(stores.size() - 1);
  return stores.size() - 1;
}

QueryId CepStage::Impl::add(Query q, Sink sink) {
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
    c->plan.reach = 0;
    for (const auto& orientations : c->by_stream) {
      for (const Orientation& o : orientations) {
        for (const auto& b : o.back) {
          for (const std::int32_t v : b) c->plan.reach = std::max(c->plan.reach, v < 0 ? -v : v);
        }
      }
    }
    for (std::size_t store : c->store) stores[store]->make_spatial();
  }
  queries.push_back(std::move(c));
  const auto id = static_cast<QueryId>(queries.size() - 1);
  add_tasks(*queries.back());
  return id;
}

void CepStage::Impl::add_tasks(CompiledQuery& c) {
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

bool CepStage::Impl::same_rows(const Orientation& a, const Orientation& b) {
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

bool CepStage::Impl::can_pair(const Task& t, const Task& u, std::size_t stream) const {
  if (kernel == ScanKernel::portable || t.kind != Task::Kind::scan || u.kind != Task::Kind::scan || t.c == u.c ||
      t.other == u.other || !t.o->short_rows || !u.o->short_rows || !same_rows(*t.o, *u.o)) {
    return false;
  }
  const bool time_windows = t.other->spec().kind == WindowKind::time && u.other->spec().kind == WindowKind::time;
  const bool shareable = t.other->partner() == u.other || (!t.other->shared() && !u.other->shared());
  const auto of_u = std::count_if(plain_tasks[stream].begin(), plain_tasks[stream].end(), [&](const Task& v) { return v.c == u.c; });
  return time_windows && shareable && of_u == 1;
}

void CepStage::Impl::pair_tasks() {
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

}  // namespace swarmgrid::cep
