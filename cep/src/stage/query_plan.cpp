// The compilation of a query for the stage (query_plan.hpp): the analysis of its where clause (the bounds
// of the two events' coordinate differences, the conditions that depend on those differences only, the
// residual ones) and, for the spatial shape, each orientation's rows of blocks to probe.
#include "stage/query_plan.hpp"

#include <algorithm>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <utility>
#include <string>

namespace swarmgrid::cep::internal {

namespace {

struct Linear {
  std::uint8_t alias;
  Property axis;
  std::int64_t k;
};

bool is_axis(Property p) { return p == Property::x || p == Property::y || p == Property::z; }
int axis_index(Property p) { return p == Property::x ? 0 : p == Property::y ? 1 : 2; }

std::optional<std::int64_t> constant(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  switch (n.kind) {
    case ExprKind::integer: return n.value;
    case ExprKind::negate:
      if (auto a = constant(q, n.a)) return -*a;
      return std::nullopt;
    case ExprKind::add:
    case ExprKind::subtract: {
      auto a = constant(q, n.a);
      auto b = constant(q, n.b);
      if (!a || !b) return std::nullopt;
      return n.kind == ExprKind::add ? *a + *b : *a - *b;
    }
    default: return std::nullopt;
  }
}

// alias.axis + k, or nothing.
std::optional<Linear> linear(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  if (n.kind == ExprKind::property) {
    if (!is_axis(n.property)) return std::nullopt;
    return Linear{n.alias, n.property, 0};
  }
  if (n.kind == ExprKind::add || n.kind == ExprKind::subtract) {
    if (auto l = linear(q, n.a)) {
      if (auto c = constant(q, n.b)) {
        l->k += n.kind == ExprKind::add ? *c : -*c;
        return l;
      }
    }
    if (n.kind == ExprKind::add) {
      if (auto c = constant(q, n.a)) {
        if (auto l = linear(q, n.b)) {
          l->k += *c;
          return l;
        }
      }
    }
  }
  return std::nullopt;
}

// True if node i depends only on coordinate differences of the two events (so that its value at offset d
// is its value with the first event at the origin and the second at d).
bool offset_evaluable(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  auto same_axis = [&](std::initializer_list<std::int32_t> terms) {
    std::optional<Property> axis;
    bool any_linear = false;
    for (std::int32_t t : terms) {
      if (auto l = linear(q, t)) {
        if (axis && *axis != l->axis) return false;
        axis = l->axis;
        any_linear = true;
      } else if (!constant(q, t)) {
        return false;
      }
    }
    // Either every term is alias.axis + k on one axis, or all are constants.
    if (!any_linear) return true;
    for (std::int32_t t : terms) {
      if (!linear(q, t)) return false;
    }
    return true;
  };
  switch (n.kind) {
    case ExprKind::logical_and:
    case ExprKind::logical_or: return offset_evaluable(q, n.a) && offset_evaluable(q, n.b);
    case ExprKind::logical_not: return offset_evaluable(q, n.a);
    case ExprKind::equal:
    case ExprKind::not_equal:
    case ExprKind::less:
    case ExprKind::less_equal:
    case ExprKind::greater:
    case ExprKind::greater_equal:
      return q.node(n.a).type == ValueType::integer && same_axis({n.a, n.b});
    case ExprKind::in_range: return same_axis({n.a, n.b, n.c});
    default: return false;
  }
}

struct Bound {
  int axis;
  std::int64_t lo, hi;  // first.axis - second.axis in [lo, hi]
};

// A conjunct that bounds (first - second) on one axis: `P.c + k0 in [Q.c + k1 : Q.c + k2]` or
// `P.c + k1 = Q.c + k2`, with P and Q the two different aliases.
std::optional<Bound> bound_of(const Query& q, std::int32_t i) {
  const ExprNode& n = q.node(i);
  std::optional<Linear> p, lo, hi;
  std::int64_t lo_adjust = 0, hi_adjust = 0;
  if (n.kind == ExprKind::in_range) {
    p = linear(q, n.a);
    lo = linear(q, n.b);
    hi = linear(q, n.c);
    bool lo_in = n.low_inclusive, hi_in = n.high_inclusive;
    // A low bound above the high one is swapped, as Esper (and the evaluator) do, each bound keeping its
    // own bracket: on the same alias and axis the order is the offsets' (both bounds move together).
    if (lo && hi && lo->alias == hi->alias && lo->axis == hi->axis && lo->k > hi->k) {
      std::swap(lo, hi);
      std::swap(lo_in, hi_in);
    }
    lo_adjust = lo_in ? 0 : 1;
    hi_adjust = hi_in ? 0 : -1;
  } else if (n.kind == ExprKind::equal) {
    p = linear(q, n.a);
    lo = hi = linear(q, n.b);
  } else {
    return std::nullopt;
  }
  if (!p || !lo || !hi) return std::nullopt;
  if (p->axis != lo->axis || p->axis != hi->axis || lo->alias != hi->alias || p->alias == lo->alias) {
    return std::nullopt;
  }
  // P.c + k0 in [Q.c + k1 + lo_adjust, Q.c + k2 + hi_adjust]  =>  P.c - Q.c in [k1 + la - k0, k2 + ha - k0]
  std::int64_t l = lo->k + lo_adjust - p->k;
  std::int64_t h = hi->k + hi_adjust - p->k;
  if (p->alias == 1) {  // normalise to first (alias 0) minus second (alias 1)
    std::swap(l, h);
    l = -l;
    h = -h;
  }
  return Bound{axis_index(p->axis), l, h};
}

void flatten_and(const Query& q, std::int32_t i, std::vector<std::int32_t>& out) {
  const ExprNode& n = q.node(i);
  if (n.kind == ExprKind::logical_and) {
    flatten_and(q, n.a, out);
    flatten_and(q, n.b, out);
  } else {
    out.push_back(i);
  }
}

}  // namespace

std::int64_t ticks_of(const WindowSpec& w, std::int64_t tick_ms) {
  if (w.kind != WindowKind::time) return 0;
  return (w.duration_ms + tick_ms - 1) / tick_ms;
}

void compile_query(CompiledQuery& c, const BlockGrid& grid, std::int32_t& halo, std::int32_t& reach_planes) {
  const Query& q = c.query;
  if (q.streams.size() == 1) {
    Orientation o;
    o.arrive = 0;
    o.other_store = c.store[0];
    c.by_stream[static_cast<std::size_t>(q.streams[0].stream)].push_back(o);
    c.plan = {PlanKind::general, 0, "one stream: each arriving event is tested alone", {}};
    return;
  }
  // Two streams: try the spatial shape.
  std::vector<std::int32_t> conjuncts;
  if (q.where >= 0) flatten_and(q, q.where, conjuncts);
  std::int64_t lo[3], hi[3];
  bool bounded[3] = {false, false, false};
  std::vector<std::int32_t> coordinate_only;
  for (std::int32_t conj : conjuncts) {
    if (auto b = bound_of(q, conj)) {
      const int a = b->axis;
      lo[a] = bounded[a] ? std::max(lo[a], b->lo) : b->lo;
      hi[a] = bounded[a] ? std::min(hi[a], b->hi) : b->hi;
      bounded[a] = true;
    }
    if (offset_evaluable(q, conj)) {
      coordinate_only.push_back(conj);
    } else {
      c.residual.push_back(conj);
    }
  }
  const bool spatial = bounded[0] && bounded[1] && bounded[2];
  // Both events of a match lie in the zone, so their difference along an axis of `side` cells is within
  // +-(side - 1): the box is clipped to that, which loses no match and bounds the enumeration below by the
  // zone whatever the query's text asks for (a box of [B.y - 4 : B.y + 625] on a zone 6 cells high).
  const std::int64_t side[3] = {grid.zone.x, grid.zone.y, grid.zone.z};
  for (int a = 0; a < 3 && spatial; ++a) {
    lo[a] = std::max(lo[a], -(side[a] - 1));
    hi[a] = std::min(hi[a], side[a] - 1);
  }
  std::int64_t volume = 1;
  for (int a = 0; a < 3 && spatial; ++a) volume *= std::max<std::int64_t>(0, hi[a] - lo[a] + 1);
  // A larger box (16^3) is matched by the general plan: the probes' tables grow with the box times a
  // block's 64 cells.
  const bool small_box = spatial && volume <= 4096;

  // Orientations: an event of stream s takes every position whose stream is s.
  for (int pos = 0; pos < 2; ++pos) {
    Orientation o;
    o.arrive = pos;
    o.other_store = c.store[1 - pos];
    const auto s = static_cast<std::size_t>(q.streams[static_cast<std::size_t>(pos)].stream);
    o.skip_self = pos == 1 && q.streams[0].stream == q.streams[1].stream;
    c.by_stream[s].push_back(o);
  }
  if (!small_box) {
    c.residual.clear();
    c.plan = {PlanKind::general, 0,
              spatial ? "general: the coordinate box is too large for a spatial probe"
                      : "general: the where clause does not bound the x, y and z differences of the two events",
              {}};
    return;
  }
  // Enumerate d = second - first over the box (first - second in [lo, hi]  =>  d in [-hi, -lo]) and keep
  // the offsets at which every coordinate-only condition holds.
  std::vector<std::array<std::int32_t, 3>> kept;
  Event first{}, second{};
  const Event* tuple[2] = {&first, &second};
  for (std::int64_t dz = -hi[2]; dz <= -lo[2]; ++dz) {
    for (std::int64_t dy = -hi[1]; dy <= -lo[1]; ++dy) {
      for (std::int64_t dx = -hi[0]; dx <= -lo[0]; ++dx) {
        second.x = static_cast<std::int32_t>(dx);
        second.y = static_cast<std::int32_t>(dy);
        second.z = static_cast<std::int32_t>(dz);
        bool ok = true;
        for (std::int32_t conj : coordinate_only) ok = ok && evaluate(q, conj, tuple) != 0;
        if (ok) kept.push_back({static_cast<std::int32_t>(dx), static_cast<std::int32_t>(dy), static_cast<std::int32_t>(dz)});
      }
    }
  }
  const std::int64_t BX = grid.bx, BY = grid.by;
  auto floor_div = [](std::int32_t v) { return v >= 0 ? v / kBlockSide : -((-v + kBlockSide - 1) / kBlockSide); };
  for (auto& list : c.by_stream) {
    for (Orientation& o : list) {
      const int sign = o.arrive == 0 ? 1 : -1;  // arriving second: candidates at -d
      o.probes.clear();
      o.back.clear();
      for (const auto& d : kept) o.back.push_back({-sign * d[0], -sign * d[1], -sign * d[2]});
      // For each position p of the arriving event in its block, the candidate cells p + d, grouped by the
      // block they fall in (a std::map keeps the blocks in memory order, so a probe reads forwards).
      for (std::int32_t lz = 0; lz < kBlockSide; ++lz) {
        for (std::int32_t ly = 0; ly < kBlockSide; ++ly) {
          for (std::int32_t lx = 0; lx < kBlockSide; ++lx) {
            const std::uint32_t p = BlockGrid::cell_in_block(lx, ly, lz);
            std::map<std::array<std::int32_t, 3>, std::uint64_t> by_block;  // (dbz, dby, dbx) -> mask
            for (const auto& d : kept) {
              const std::int32_t cx = lx + sign * d[0], cy = ly + sign * d[1], cz = lz + sign * d[2];
              const std::int32_t dbx = floor_div(cx), dby = floor_div(cy), dbz = floor_div(cz);
              by_block[{dbz, dby, dbx}] |= std::uint64_t{1} << BlockGrid::cell_in_block(
                                               cx - dbx * kBlockSide, cy - dby * kBlockSide, cz - dbz * kBlockSide);
            }
            o.probe_start[p] = static_cast<std::uint32_t>(o.probes.size());
            // Blocks with the same (dbz, dby) and consecutive dbx form a row (the map's order is the
            // index's memory order).
            for (const auto& [b, mask] : by_block) {
              RowProbe* row = o.probes.size() > o.probe_start[p] ? &o.probes.back() : nullptr;
              if (row && row->dbz == b[0] && row->dby == b[1] && row->dbx + row->len == b[2] && row->len < kRowBlocks) {
                row->mask[row->len++] = mask;
              } else {
                o.probes.push_back({b[2], b[1], b[0], 1, b[2] + BX * (b[1] + BY * static_cast<std::int64_t>(b[0])), {mask}, {}});
              }
            }
          }
        }
      }
      o.probe_start[kBlockSide * kBlockSide * kBlockSide] = static_cast<std::uint32_t>(o.probes.size());
      for (int a = 0; a < 3; ++a) {
        o.reach_lo[a] = std::numeric_limits<std::int32_t>::max();
        o.reach_hi[a] = std::numeric_limits<std::int32_t>::min();
      }
      o.short_rows = std::all_of(o.probes.begin(), o.probes.end(), [](const RowProbe& row) { return row.len <= 2; });
      for (RowProbe& row : o.probes) {
        for (int m = 1; m < kRowBlocks; ++m) row.upto[m - 1] = static_cast<std::uint8_t>(std::min(m, row.len));
        // run_tick's rebuild in steps: the farthest row (y) and plane (z) any probe reads from its arrival's block.
        halo = std::max({halo, row.dby, -row.dby});
        reach_planes = std::max({reach_planes, row.dbz, -row.dbz});
        const std::int32_t first_block[3] = {row.dbx, row.dby, row.dbz};
        const std::int32_t last_block[3] = {row.dbx + row.len - 1, row.dby, row.dbz};
        for (int a = 0; a < 3; ++a) {
          o.reach_lo[a] = std::min(o.reach_lo[a], first_block[a]);
          o.reach_hi[a] = std::max(o.reach_hi[a], last_block[a]);
        }
      }
    }
  }
  if (c.residual.size() == 1) {
    const ExprNode& n = q.node(c.residual[0]);
    if (n.kind == ExprKind::not_equal) {
      const ExprNode& l = q.node(n.a);
      const ExprNode& r = q.node(n.b);
      c.residual_is_distinct_names = l.kind == ExprKind::property && r.kind == ExprKind::property &&
                                     l.property == Property::name && r.property == Property::name && l.alias != r.alias;
    }
  }
  // Symmetric self-join over one shared window: probe once, emit both orientations.
  bool symmetric = c.store[0] == c.store[1] && (c.residual.empty() || c.residual_is_distinct_names);
  if (symmetric) {
    std::vector<std::array<std::int32_t, 3>> sorted = kept, negated;
    for (const auto& d : kept) negated.push_back({-d[0], -d[1], -d[2]});
    std::sort(sorted.begin(), sorted.end());
    std::sort(negated.begin(), negated.end());
    symmetric = sorted == negated;
  }
  if (symmetric) {
    auto& list = c.by_stream[static_cast<std::size_t>(q.streams[0].stream)];
    list.resize(1);
    list[0].mirrored = true;
  }
  c.plan = {PlanKind::spatial, kept.size(),
            "spatial: " + std::to_string(kept.size()) + " cell offsets probed per arriving event" +
                (symmetric ? " (symmetric self-join: one probe for both orientations), " : ", ") +
                std::to_string(c.residual.size()) + " condition(s) checked per candidate",
            {}};
}

}  // namespace swarmgrid::cep::internal
