#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <cassert>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "paper_queries.hpp"  // generated from cep/queries/*.epl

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

constexpr std::uint64_t kNoLink = 0;  // links and cell heads store seq + 1; 0 means none

struct Slot {
  Event event;
  std::uint64_t uid = 0;           // the arrival's identity, the same in every window it entered
  std::uint64_t previous_in_cell = kNoLink;
  bool alive = true;
};

// One window over one stream: a ring of slots in arrival order (sequence numbers tail .. head-1 are live or
// replaced), plus, when a spatial query uses it, a per-cell chain from the newest event to the oldest.
class WindowStore {
 public:
  WindowStore(StreamType stream, const WindowSpec& spec, std::int64_t ticks, const Zone& zone)
      : stream_(stream), spec_(spec), ticks_(ticks), zone_(zone) {
    ring_.resize(64);
    mask_ = 63;
  }

  StreamType stream() const noexcept { return stream_; }
  const WindowSpec& spec() const noexcept { return spec_; }
  std::size_t live() const noexcept { return live_; }
  std::uint64_t tail() const noexcept { return tail_; }
  std::uint64_t head() const noexcept { return head_; }
  const Slot& slot(std::uint64_t seq) const noexcept { return ring_[seq & mask_]; }
  bool spatial() const noexcept { return !cell_head_.empty(); }

  void make_spatial() {
    if (spatial()) return;
    cell_head_.assign(zone_.cells(), kNoLink);
    for (std::uint64_t s = tail_; s < head_; ++s) link(s);
  }

  std::uint64_t cell_of(const Event& e) const noexcept {
    return static_cast<std::uint64_t>(e.x) +
           static_cast<std::uint64_t>(zone_.x) *
               (static_cast<std::uint64_t>(e.y) + static_cast<std::uint64_t>(zone_.y) * static_cast<std::uint64_t>(e.z));
  }
  // The newest live-or-replaced sequence number in a cell, or nothing.
  std::uint64_t cell_link(std::uint64_t cell) const noexcept { return cell_head_[cell]; }
  bool link_live(std::uint64_t link) const noexcept { return link > tail_; }  // link = seq + 1 >= tail + 1

  // Drops events of a time window that arrived at t0 with t0 + ticks <= t; reclaims replaced events.
  void expire(Tick t) {
    if (spec_.kind == WindowKind::time) {
      while (tail_ < head_ && static_cast<std::int64_t>(slot(tail_).event.tick) + ticks_ <= static_cast<std::int64_t>(t)) {
        if (slot(tail_).alive) --live_;
        ++tail_;
      }
    } else {
      while (tail_ < head_ && !slot(tail_).alive) ++tail_;
      if (head_ - tail_ > 2 * live_ + 1024) compact();
    }
  }

  // Makes room for `incoming` more events without moving any slot during the tick (matches point into it).
  void reserve(std::size_t incoming) {
    const std::uint64_t need = head_ - tail_ + incoming;
    if (need <= ring_.size()) return;
    std::size_t cap = ring_.size();
    while (cap < need) cap *= 2;
    std::vector<Slot> bigger(cap);
    const std::uint64_t new_mask = cap - 1;
    for (std::uint64_t s = tail_; s < head_; ++s) bigger[s & new_mask] = ring_[s & mask_];
    ring_ = std::move(bigger);
    mask_ = new_mask;
  }

  const Slot& insert(const Event& e, std::uint64_t uid) {
    assert(head_ - tail_ < ring_.size());
    if (spec_.kind == WindowKind::unique) replace_previous(e);
    const std::uint64_t seq = head_++;
    Slot& s = ring_[seq & mask_];
    s.event = e;
    s.uid = uid;
    s.alive = true;
    s.previous_in_cell = kNoLink;
    ++live_;
    if (spec_.kind == WindowKind::unique) remember(e, seq);
    if (spatial()) link(seq);
    return s;
  }

 private:
  void link(std::uint64_t seq) {
    Slot& s = ring_[seq & mask_];
    const std::uint64_t cell = cell_of(s.event);
    s.previous_in_cell = cell_head_[cell];
    cell_head_[cell] = seq + 1;
  }

  std::int64_t key_of(const Event& e) const noexcept { return property_value(e, spec_.unique_key); }

  void replace_previous(const Event& e) {
    const std::int64_t key = key_of(e);
    std::uint64_t previous = kNoLink;
    if (spec_.unique_key == Property::name) {
      const auto k = static_cast<std::size_t>(key);
      if (k < latest_by_name_.size()) previous = latest_by_name_[k];
    } else if (auto it = latest_by_value_.find(key); it != latest_by_value_.end()) {
      previous = it->second;
    }
    if (previous != kNoLink && previous > tail_) {
      Slot& old = ring_[(previous - 1) & mask_];
      if (old.alive) {
        old.alive = false;
        --live_;
      }
    }
  }

  void remember(const Event& e, std::uint64_t seq) {
    const std::int64_t key = key_of(e);
    if (spec_.unique_key == Property::name) {
      const auto k = static_cast<std::size_t>(key);
      if (k >= latest_by_name_.size()) latest_by_name_.resize(std::max<std::size_t>(k + 1, latest_by_name_.size() * 2), kNoLink);
      latest_by_name_[k] = seq + 1;
    } else {
      latest_by_value_[key] = seq + 1;
    }
  }

  // Unique windows only: copies the live events to fresh sequence numbers (all above the old ones, so every
  // old link and cell head becomes stale at once) and relinks them.
  void compact() {
    std::vector<Slot> live_slots;
    live_slots.reserve(live_);
    for (std::uint64_t s = tail_; s < head_; ++s) {
      if (slot(s).alive) live_slots.push_back(slot(s));
    }
    const std::uint64_t base = head_;
    tail_ = base;
    head_ = base;
    live_ = 0;
    latest_by_name_.assign(latest_by_name_.size(), kNoLink);
    latest_by_value_.clear();
    reserve(live_slots.size());
    for (const Slot& s : live_slots) insert(s.event, s.uid);
  }

  StreamType stream_;
  WindowSpec spec_;
  std::int64_t ticks_;
  Zone zone_;
  std::vector<Slot> ring_;
  std::uint64_t mask_ = 0;
  std::uint64_t tail_ = 0;
  std::uint64_t head_ = 0;
  std::size_t live_ = 0;
  std::vector<std::uint64_t> cell_head_;        // spatial only: seq + 1 of the newest event per cell
  std::vector<std::uint64_t> latest_by_name_;   // unique by a name: seq + 1 per name id
  std::unordered_map<std::int64_t, std::uint64_t> latest_by_value_;  // unique by another property
};

struct Offset {
  std::int32_t dx, dy, dz;
  std::int64_t delta;  // dx + X * (dy + Y * dz)
};

// One way an arriving event takes part in a query: it fills position `arrive` (0 = first stream item,
// 1 = second) and the candidates come from the window of the other position.
struct Orientation {
  int arrive = 0;
  std::size_t other_store = 0;
  bool skip_self = false;  // the second orientation of a self-join: the pair (e, e) was already considered
  std::vector<Offset> offsets;
  std::int32_t lo[3] = {0, 0, 0};  // the offsets' bounding box, for the boundary fast path
  std::int32_t hi[3] = {0, 0, 0};
};

struct CompiledQuery {
  Query query;
  Sink sink;
  QueryPlan plan;
  std::size_t store[2] = {0, 0};
  std::vector<std::int32_t> residual;   // conditions checked per candidate (spatial path)
  bool residual_is_distinct_names = false;
  std::vector<Orientation> by_stream[kStreamTypes];  // orientations an arriving event of each stream takes
  std::vector<Match> batch;
};

// ---- compile-time analysis of the where clause ----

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
    lo_adjust = n.low_inclusive ? 0 : 1;
    hi_adjust = n.high_inclusive ? 0 : -1;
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

std::int64_t ticks_of(const WindowSpec& w, std::int64_t tick_ms) {
  if (w.kind != WindowKind::time) return 0;
  return (w.duration_ms + tick_ms - 1) / tick_ms;
}

int stream_order(StreamType s) {
  switch (s) {
    case StreamType::SObsEvent: return 0;
    case StreamType::MObsEvent: return 1;
    case StreamType::DroneLocEvent: return 2;
  }
  return 3;
}

}  // namespace

struct CepStage::Impl {
  StageConfig config;
  EventQueue queue;
  StageCounters counters;
  std::vector<std::unique_ptr<WindowStore>> stores;
  std::vector<std::unique_ptr<CompiledQuery>> queries;
  std::vector<std::size_t> stores_by_stream[kStreamTypes];
  std::vector<QueryId> queries_by_stream[kStreamTypes];
  std::vector<const Slot*> inserted;  // per store: the slot of the event arriving now
  std::vector<Event> drained;
  std::vector<Event> pending;         // early events, for later ticks
  std::vector<Event> admitted;
  struct Key {
    std::uint64_t primary;  // stream order << 40 | cell
    NameId name;
    std::uint32_t index;
  };
  std::vector<Key> keys;
  std::vector<Tick> last_seen[kStreamTypes];  // tick + 1 at which each name was last admitted
  std::uint64_t next_uid = 1;
  std::optional<Tick> last_tick;

  explicit Impl(const StageConfig& c) : config(c), queue(c.queue_capacity) {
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
    inserted.push_back(nullptr);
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
    compile(*c);
    queries.push_back(std::move(c));
    const auto id = static_cast<QueryId>(queries.size() - 1);
    bool listed[kStreamTypes] = {false, false, false};
    for (const auto& s : queries.back()->query.streams) {
      const auto k = static_cast<std::size_t>(s.stream);
      if (!listed[k]) queries_by_stream[k].push_back(id);
      listed[k] = true;
    }
    return id;
  }

  void compile(CompiledQuery& c) {
    const Query& q = c.query;
    if (q.streams.size() == 1) {
      Orientation o;
      o.arrive = 0;
      o.other_store = c.store[0];
      c.by_stream[static_cast<std::size_t>(q.streams[0].stream)].push_back(o);
      c.plan = {PlanKind::general, 0, "one stream: each arriving event is tested alone"};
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
    std::int64_t volume = 1;
    for (int a = 0; a < 3 && spatial; ++a) volume *= std::max<std::int64_t>(0, hi[a] - lo[a] + 1);
    const bool small_box = spatial && volume <= 32768;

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
                        : "general: the where clause does not bound the x, y and z differences of the two events"};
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
    for (auto* s : {&stores[c.store[0]], &stores[c.store[1]]}) (*s)->make_spatial();
    const std::int64_t X = config.zone.x, Y = config.zone.y;
    for (auto& list : c.by_stream) {
      for (Orientation& o : list) {
        const int sign = o.arrive == 0 ? 1 : -1;  // arriving second: candidates at -d
        for (int a = 0; a < 3; ++a) {
          o.lo[a] = std::numeric_limits<std::int32_t>::max();
          o.hi[a] = std::numeric_limits<std::int32_t>::min();
        }
        for (const auto& d : kept) {
          Offset off{sign * d[0], sign * d[1], sign * d[2], 0};
          off.delta = off.dx + X * (off.dy + Y * static_cast<std::int64_t>(off.dz));
          const std::int32_t v[3] = {off.dx, off.dy, off.dz};
          for (int a = 0; a < 3; ++a) {
            o.lo[a] = std::min(o.lo[a], v[a]);
            o.hi[a] = std::max(o.hi[a], v[a]);
          }
          o.offsets.push_back(off);
        }
        // Probe in memory order, so consecutive probes walk the cell array forwards.
        std::sort(o.offsets.begin(), o.offsets.end(), [](const Offset& l, const Offset& r) { return l.delta < r.delta; });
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
    c.plan = {PlanKind::spatial, kept.size(),
              "spatial: " + std::to_string(kept.size()) + " cell offsets probed per arriving event, " +
                  std::to_string(c.residual.size()) + " condition(s) checked per candidate"};
  }

  void run_tick(Tick t, std::span<const Event> incoming) {
    if (last_tick && t <= *last_tick) {
      throw std::invalid_argument("CEP stage: tick " + std::to_string(t) + " after tick " + std::to_string(*last_tick) +
                                  " (ticks must increase)");
    }
    last_tick = t;
    counters.drained += incoming.size();
    admit(t, incoming);
    order();
    for (std::size_t s = 0; s < stores.size(); ++s) stores[s]->expire(t);
    // Reserve room for this tick's arrivals so that no slot moves while matches point into the windows.
    std::size_t per_stream[kStreamTypes] = {0, 0, 0};
    for (const Event& e : admitted) ++per_stream[static_cast<std::size_t>(e.type)];
    for (auto& store : stores) store->reserve(per_stream[static_cast<std::size_t>(store->stream())]);
    for (auto& q : queries) q->batch.clear();
    for (const Key& k : keys) arrive(admitted[k.index]);
    for (auto& q : queries) {
      counters.matches += q->batch.size();
      if (q->sink) q->sink(MatchBatch(q->query, t, q->batch));
    }
  }

  void admit(Tick t, std::span<const Event> incoming) {
    admitted.clear();
    // Early events held from earlier ticks whose tick has come.
    std::vector<Event> still_pending;
    bool held_back_before = false;  // true while re-considering events held from an earlier tick
    auto consider = [&](const Event& e) {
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

  void order() {
    keys.resize(admitted.size());
    const std::uint64_t X = static_cast<std::uint64_t>(config.zone.x), Y = static_cast<std::uint64_t>(config.zone.y);
    for (std::size_t i = 0; i < admitted.size(); ++i) {
      const Event& e = admitted[i];
      const std::uint64_t cell = static_cast<std::uint64_t>(e.x) +
                                 X * (static_cast<std::uint64_t>(e.y) + Y * static_cast<std::uint64_t>(e.z));
      keys[i] = {(static_cast<std::uint64_t>(stream_order(e.type)) << 40) | cell, e.name, static_cast<std::uint32_t>(i)};
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.primary != b.primary ? a.primary < b.primary : a.name < b.name;
    });
  }

  void arrive(const Event& e) {
    const std::uint64_t uid = next_uid++;
    const auto s = static_cast<std::size_t>(e.type);
    for (std::size_t store : stores_by_stream[s]) inserted[store] = &stores[store]->insert(e, uid);
    for (QueryId id : queries_by_stream[s]) {
      CompiledQuery& c = *queries[id];
      for (const Orientation& o : c.by_stream[s]) {
        const Slot& me = *inserted[c.store[o.arrive]];
        if (c.query.streams.size() == 1) {
          const Event* tuple[2] = {&me.event, nullptr};
          if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) c.batch.push_back({&me.event, nullptr});
        } else if (c.plan.kind == PlanKind::spatial) {
          probe_spatial(c, o, me);
        } else {
          probe_general(c, o, me);
        }
      }
    }
  }

  bool residual_holds(const CompiledQuery& c, const Event* first, const Event* second) const {
    if (c.residual_is_distinct_names) return first->name != second->name;
    const Event* tuple[2] = {first, second};
    for (std::int32_t r : c.residual) {
      if (evaluate(c.query, r, tuple) == 0) return false;
    }
    return true;
  }

  void emit_chain(CompiledQuery& c, const Orientation& o, const Slot& me, const WindowStore& other, std::uint64_t cell) {
    for (std::uint64_t link = other.cell_link(cell); other.link_live(link);) {
      const Slot& cand = other.slot(link - 1);
      link = cand.previous_in_cell;
      if (!cand.alive || (o.skip_self && cand.uid == me.uid)) continue;
      const Event* first = o.arrive == 0 ? &me.event : &cand.event;
      const Event* second = o.arrive == 0 ? &cand.event : &me.event;
      if (residual_holds(c, first, second)) c.batch.push_back({first, second});
    }
  }

  void probe_spatial(CompiledQuery& c, const Orientation& o, const Slot& me) {
    const WindowStore& other = *stores[o.other_store];
    const Event& e = me.event;
    const Zone& z = config.zone;
    const auto base = static_cast<std::int64_t>(other.cell_of(e));
    const bool interior = e.x + o.lo[0] >= 0 && e.x + o.hi[0] < z.x && e.y + o.lo[1] >= 0 && e.y + o.hi[1] < z.y &&
                          e.z + o.lo[2] >= 0 && e.z + o.hi[2] < z.z;
    if (interior) {
      for (const Offset& off : o.offsets) emit_chain(c, o, me, other, static_cast<std::uint64_t>(base + off.delta));
    } else {
      for (const Offset& off : o.offsets) {
        if (!z.contains(e.x + off.dx, e.y + off.dy, e.z + off.dz)) continue;
        emit_chain(c, o, me, other, static_cast<std::uint64_t>(base + off.delta));
      }
    }
  }

  void probe_general(CompiledQuery& c, const Orientation& o, const Slot& me) {
    const WindowStore& other = *stores[o.other_store];
    for (std::uint64_t s = other.tail(); s < other.head(); ++s) {
      const Slot& cand = other.slot(s);
      if (!cand.alive || (o.skip_self && cand.uid == me.uid)) continue;
      const Event* tuple[2] = {o.arrive == 0 ? &me.event : &cand.event, o.arrive == 0 ? &cand.event : &me.event};
      if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) c.batch.push_back({tuple[0], tuple[1]});
    }
  }
};

CepStage::CepStage(const StageConfig& config) : impl_(std::make_unique<Impl>(config)) {}
CepStage::~CepStage() = default;
QueryId CepStage::add_query(Query q, Sink sink) { return impl_->add(std::move(q), std::move(sink)); }
const QueryPlan& CepStage::plan(QueryId id) const { return impl_->queries.at(id)->plan; }
const Query& CepStage::query(QueryId id) const { return impl_->queries.at(id)->query; }
EventQueue& CepStage::queue() noexcept { return impl_->queue; }

void CepStage::process_tick(Tick t) {
  impl_->drained.clear();
  impl_->queue.drain(impl_->drained);
  impl_->run_tick(t, impl_->drained);
}

void CepStage::process_tick(Tick t, std::span<const Event> events) { impl_->run_tick(t, events); }

const StageCounters& CepStage::counters() const noexcept { return impl_->counters; }

std::size_t CepStage::window_events() const noexcept {
  std::size_t n = 0;
  for (const auto& s : impl_->stores) n += s->live();
  return n;
}

}  // namespace swarmgrid::cep
