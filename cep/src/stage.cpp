#include "swarmgrid/cep/stage.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cstring>
#include <limits>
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
constexpr Tick kReplaced = std::numeric_limits<Tick>::max();  // Link::tick of an event a unique window replaced

// What a probe reads of a candidate, 16 bytes, kept apart from the 32-byte events so that a chain walk
// touches four candidates per cache line: the previous event in the same cell, and the candidate's name
// and tick (enough for the paper's residual `A.droneName != B.droneName` and for recognising an event
// itself: one entity reports once per tick, so (name, tick) identifies an event of a stream).
struct Link {
  std::uint64_t previous_in_cell = kNoLink;
  NameId name = 0;
  Tick tick = 0;  // kReplaced: no longer in the window
};
static_assert(sizeof(Link) == 16);

// One window over one stream: a ring of events in arrival order (sequence numbers tail .. head-1 are live
// or replaced), plus, when a spatial query uses it, a per-cell chain from the newest event to the oldest.
class WindowStore {
 public:
  WindowStore(StreamType stream, const WindowSpec& spec, std::int64_t ticks, const Zone& zone)
      : stream_(stream), spec_(spec), ticks_(ticks), zone_(zone), events_(64), links_(64), mask_(63) {}

  StreamType stream() const noexcept { return stream_; }
  const WindowSpec& spec() const noexcept { return spec_; }
  std::size_t live() const noexcept { return live_; }
  std::uint64_t tail() const noexcept { return tail_; }
  std::uint64_t head() const noexcept { return head_; }
  const Event& event(std::uint64_t seq) const noexcept { return events_[seq & mask_]; }
  const Link& link(std::uint64_t seq) const noexcept { return links_[seq & mask_]; }
  const Event* events_data() const noexcept { return events_.data(); }
  const Link* links_data() const noexcept { return links_.data(); }
  std::uint64_t mask() const noexcept { return mask_; }
  bool spatial() const noexcept { return !cell_head_.empty(); }

  void make_spatial() {
    if (spatial()) return;
    cell_head_.assign(zone_.cells(), kNoLink);
    occupied_.assign(zone_.cells() / 8 + 16, 0);  // + padding for the 8-byte loads of bits_from
    for (std::uint64_t s = tail_; s < head_; ++s) chain(s);
  }

  // Occupancy bitmap, one bit per cell: set when an event enters the cell, cleared lazily by a probe that
  // finds the cell's chain expired. A clear bit means the cell holds no event of the window.
  // bits_from(c): bit k is cell c + k's bit, for k < 57.
  std::uint64_t bits_from(std::uint64_t cell) const noexcept {
    std::uint64_t w;
    std::memcpy(&w, occupied_.data() + (cell >> 3), sizeof w);
    return w >> (cell & 7);
  }
  bool maybe_occupied(std::uint64_t cell) const noexcept { return (occupied_[cell >> 3] >> (cell & 7)) & 1u; }
  void clear_occupied(std::uint64_t cell) noexcept {
    occupied_[cell >> 3] = static_cast<std::uint8_t>(occupied_[cell >> 3] & ~(1u << (cell & 7)));
  }
  // Clears the cell's bit unless `keep` (for a cell whose bit is set), with a store either way.
  void keep_occupied_if(std::uint64_t cell, bool keep) noexcept {
    const unsigned drop = (keep ? 0u : 1u) << (cell & 7);
    occupied_[cell >> 3] = static_cast<std::uint8_t>(occupied_[cell >> 3] & ~drop);
  }

  std::uint64_t cell_of(const Event& e) const noexcept {
    return static_cast<std::uint64_t>(e.x - zone_.x0) +
           static_cast<std::uint64_t>(zone_.x) * (static_cast<std::uint64_t>(e.y - zone_.y0) +
                                                  static_cast<std::uint64_t>(zone_.y) * static_cast<std::uint64_t>(e.z - zone_.z0));
  }
  // seq + 1 of the newest event in a cell (or stale, or kNoLink).
  std::uint64_t cell_link(std::uint64_t cell) const noexcept { return cell_head_[cell]; }

  // Drops events of a time window that arrived at t0 with t0 + ticks <= t; reclaims replaced events.
  void expire(Tick t) {
    if (spec_.kind == WindowKind::time) {
      while (tail_ < head_ && static_cast<std::int64_t>(event(tail_).tick) + ticks_ <= static_cast<std::int64_t>(t)) {
        --live_;
        ++tail_;
      }
    } else {
      while (tail_ < head_ && link(tail_).tick == kReplaced) ++tail_;
      if (head_ - tail_ > 2 * live_ + 1024) compact();
    }
  }

  // Makes room for `incoming` more events without moving any during the tick (matches point into them).
  void reserve(std::size_t incoming) {
    const std::uint64_t need = head_ - tail_ + incoming;
    if (need <= events_.size()) return;
    std::size_t cap = events_.size();
    while (cap < need) cap *= 2;
    std::vector<Event> more_events(cap);
    std::vector<Link> more_links(cap);
    const std::uint64_t new_mask = cap - 1;
    for (std::uint64_t s = tail_; s < head_; ++s) {
      more_events[s & new_mask] = events_[s & mask_];
      more_links[s & new_mask] = links_[s & mask_];
    }
    events_ = std::move(more_events);
    links_ = std::move(more_links);
    mask_ = new_mask;
  }

  // Returns the stored copy of e (stable until the next tick's reserve).
  const Event& insert(const Event& e) {
    assert(head_ - tail_ < events_.size());
    if (spec_.kind == WindowKind::unique) replace_previous(e);
    const std::uint64_t seq = head_++;
    events_[seq & mask_] = e;
    links_[seq & mask_] = Link{kNoLink, e.name, e.tick};
    ++live_;
    if (spec_.kind == WindowKind::unique) remember(e, seq);
    if (spatial()) chain(seq);
    return events_[seq & mask_];
  }

 private:
  void chain(std::uint64_t seq) {
    const std::uint64_t cell = cell_of(events_[seq & mask_]);
    links_[seq & mask_].previous_in_cell = cell_head_[cell];
    cell_head_[cell] = seq + 1;
    occupied_[cell >> 3] = static_cast<std::uint8_t>(occupied_[cell >> 3] | (1u << (cell & 7)));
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
      Link& old = links_[(previous - 1) & mask_];
      if (old.tick != kReplaced) {
        old.tick = kReplaced;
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
    std::vector<Event> keep;
    keep.reserve(live_);
    for (std::uint64_t s = tail_; s < head_; ++s) {
      if (link(s).tick != kReplaced) keep.push_back(event(s));
    }
    tail_ = head_;
    live_ = 0;
    latest_by_name_.assign(latest_by_name_.size(), kNoLink);
    latest_by_value_.clear();
    reserve(keep.size());
    for (const Event& e : keep) insert(e);
  }

  StreamType stream_;
  WindowSpec spec_;
  std::int64_t ticks_;
  Zone zone_;
  std::vector<Event> events_;  // ring, by seq & mask_
  std::vector<Link> links_;    // ring, parallel to events_
  std::uint64_t mask_;
  std::uint64_t tail_ = 0;
  std::uint64_t head_ = 0;
  std::size_t live_ = 0;
  std::vector<std::uint64_t> cell_head_;        // spatial only: seq + 1 of the newest event per cell
  std::vector<std::uint8_t> occupied_;          // spatial only: the occupancy bitmap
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
  // A self-join over one shared window whose offsets and residual are symmetric: both orientations find
  // the same candidates, so one probe emits (e, f) and (f, e), and (e, e) once.
  bool mirrored = false;
  std::vector<Offset> offsets;
  // The offsets grouped into x-rows (same dy, dz): an interior probe loads the occupancy bits of a row at
  // once and visits only the occupied cells among the row's offsets.
  struct Row {
    std::int64_t delta;   // linear offset of the row's first cell (dx = dx_min)
    std::uint64_t mask;   // bit k: the offset dx_min + k is in the set
  };
  std::vector<Row> rows;  // empty if a row is wider than 57 cells (then the offsets are probed one by one)
  std::int32_t lo[3] = {0, 0, 0};  // the offsets' bounding box, for the boundary fast path
  std::int32_t hi[3] = {0, 0, 0};
};

// The matches of one query in one tick: a plain growable buffer of trivially copyable pairs, written
// through a cursor in the probe's inner loop (one capacity check per candidate, not per push).
class MatchBuffer {
 public:
  void clear() noexcept { size_ = 0; }
  std::size_t size() const noexcept { return size_; }
  std::span<const Match> view() const noexcept { return {data_.get(), size_}; }
  void push_back(const Match& m) {
    if (size_ == capacity_) grow(1);
    data_[size_++] = m;
  }
  // Room for at least n more; returns the cursor (the caller writes and then calls commit).
  Match* reserve_more(std::size_t n) {
    if (capacity_ - size_ < n) grow(n);
    return data_.get() + size_;
  }
  void commit(Match* cursor) noexcept { size_ = static_cast<std::size_t>(cursor - data_.get()); }
  Match* end_of_capacity() noexcept { return data_.get() + capacity_; }

 private:
  void grow(std::size_t n) {
    const std::size_t cap = std::max<std::size_t>({capacity_ * 2, size_ + n, 1024});
    auto bigger = std::make_unique_for_overwrite<Match[]>(cap);
    std::copy(data_.get(), data_.get() + size_, bigger.get());
    data_ = std::move(bigger);
    capacity_ = cap;
  }
  std::unique_ptr<Match[]> data_;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

struct CompiledQuery {
  Query query;
  Sink sink;
  QueryPlan plan;
  std::size_t store[2] = {0, 0};
  std::vector<std::int32_t> residual;   // conditions checked per candidate (spatial path)
  bool residual_is_distinct_names = false;
  std::vector<Orientation> by_stream[kStreamTypes];  // orientations an arriving event of each stream takes
  MatchBuffer batch;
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
  std::vector<const Event*> inserted;  // per store: its copy of the event arriving now
  // The chains a probe is walking (links: seq + 1): chains[0, chain_count). Sized once to the most offsets
  // a probe has (never shrunk, so that a probe does not pay for initialising it).
  std::vector<std::uint64_t> chains;
  std::size_t chain_count = 0;
  std::vector<Event> drained;
  std::vector<Event> pending;         // early events, for later ticks
  std::vector<Event> admitted;
  struct Key {
    std::uint64_t primary;  // stream order << 61 | block_key
    NameId name;
    std::uint32_t index;
  };
  std::vector<Key> keys;
  std::vector<Tick> last_seen[kStreamTypes];  // tick + 1 at which each name was last admitted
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
        // Rows: offsets with the same (dy, dz), as a bit mask over dx from the row's smallest dx.
        bool narrow = true;
        for (std::size_t i = 0; i < o.offsets.size() && narrow;) {
          std::size_t j = i;
          while (j < o.offsets.size() && o.offsets[j].dy == o.offsets[i].dy && o.offsets[j].dz == o.offsets[i].dz) ++j;
          const std::int32_t dx_min = o.offsets[i].dx;  // sorted by delta: dx increases along the row
          Orientation::Row row{o.offsets[i].delta, 0};
          for (std::size_t k = i; k < j; ++k) {
            const std::int32_t bit = o.offsets[k].dx - dx_min;
            if (bit >= 57) narrow = false;
            else row.mask |= std::uint64_t{1} << bit;
          }
          o.rows.push_back(row);
          i = j;
        }
        if (!narrow) o.rows.clear();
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
      if (q->sink) q->sink(MatchBatch(q->query, t, q->batch.view()));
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

  // The processing order's spatial key: 8x8x8 blocks in row-major order, then the cell within its block.
  // Consecutive arrivals then probe overlapping neighbourhoods, so the cells and window entries a probe
  // touches are mostly still in cache from the previous one.
  std::uint64_t block_key(const Event& e) const noexcept {
    const auto bx_count = static_cast<std::uint64_t>((config.zone.x + 7) / 8);
    const auto by_count = static_cast<std::uint64_t>((config.zone.y + 7) / 8);
    const auto x = static_cast<std::uint64_t>(e.x - config.zone.x0), y = static_cast<std::uint64_t>(e.y - config.zone.y0),
               z = static_cast<std::uint64_t>(e.z - config.zone.z0);
    const std::uint64_t block = (z / 8 * by_count + y / 8) * bx_count + x / 8;
    return block << 9 | (z % 8) << 6 | (y % 8) << 3 | (x % 8);
  }

  void order() {
    keys.resize(admitted.size());
    for (std::size_t i = 0; i < admitted.size(); ++i) {
      const Event& e = admitted[i];
      keys[i] = {(static_cast<std::uint64_t>(stream_order(e.type)) << 61) | block_key(e), e.name, static_cast<std::uint32_t>(i)};
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.primary != b.primary ? a.primary < b.primary : a.name < b.name;
    });
  }

  void arrive(const Event& e) {
    const auto s = static_cast<std::size_t>(e.type);
    for (std::size_t store : stores_by_stream[s]) inserted[store] = &stores[store]->insert(e);
    for (QueryId id : queries_by_stream[s]) {
      CompiledQuery& c = *queries[id];
      for (const Orientation& o : c.by_stream[s]) {
        const Event& me = *inserted[c.store[o.arrive]];
        if (c.query.streams.size() == 1) {
          const Event* tuple[2] = {&me, nullptr};
          if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) c.batch.push_back({&me, nullptr});
        } else if (c.plan.kind == PlanKind::spatial) {
          probe_spatial(c, o, me);
        } else {
          probe_general(c, o, me);
        }
      }
    }
  }

  // One candidate found by a probe: emits the match(es) if the residual conditions hold.
  void consider(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other, std::uint64_t seq,
                const Link& cand) {
    if (cand.tick == kReplaced) return;
    const bool itself = cand.name == me.name && cand.tick == me.tick;
    if (o.skip_self && itself) return;
    if (c.residual_is_distinct_names) {
      if (cand.name == me.name) return;
    } else if (!c.residual.empty()) {
      const Event* tuple[2] = {o.arrive == 0 ? &me : &other.event(seq), o.arrive == 0 ? &other.event(seq) : &me};
      for (std::int32_t r : c.residual) {
        if (evaluate(c.query, r, tuple) == 0) return;
      }
    }
    const Event* found = &other.event(seq);  // its address; the event itself is read by the sink, if at all
    if (o.mirrored) {
      c.batch.push_back({&me, found});
      if (!itself) c.batch.push_back({found, &me});
    } else {
      c.batch.push_back(o.arrive == 0 ? Match{&me, found} : Match{found, &me});
    }
  }

  // Walks the chains of the probed cells together, one step of each in turn, so that the loads of several
  // chains are in flight at once instead of one dependent load after another (the chains are linked lists
  // through the window's history, and walking them one by one is bound by memory latency).
  // The paper's shape: no residual condition but `A.name != B.name` (or none), the window's arrays and the
  // match buffer held in locals. The inner loop has no data-dependent branch: both match slots are written
  // for every candidate and the cursor advances by the number that count (0, 1 or 2), and a chain stays
  // active by a conditional increment. Whether a candidate is taken (another drone or the same one, a
  // chain that ends or not) is what a branch would mispredict, and it is random here.
  template <bool kMirrored, bool kDistinctNames>
  void walk_chains_fast(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other) {
    const std::uint64_t tail_link = other.tail();
    const Link* const links = other.links_data();
    const Event* const events = other.events_data();
    const std::uint64_t mask = other.mask();
    const NameId my_name = me.name;
    const Tick my_tick = me.tick;
    const bool skip_self = o.skip_self;
    const bool arrive_first = o.arrive == 0;
    std::uint64_t* const ch = chains.data();
    std::size_t active = chain_count;
    Match* out = c.batch.reserve_more(2 * active + 64);
    Match* limit = c.batch.end_of_capacity();
    while (active > 0) {
      if (static_cast<std::size_t>(limit - out) < 2 * active) {
        c.batch.commit(out);
        out = c.batch.reserve_more(2 * active + 64);
        limit = c.batch.end_of_capacity();
      }
      std::size_t kept = 0;
      for (std::size_t i = 0; i < active; ++i) {
        const std::uint64_t seq = (ch[i] - 1) & mask;
        const Link cand = links[seq];
        ch[kept] = cand.previous_in_cell;  // kept <= i: ch[i] was read already
        kept += cand.previous_in_cell > tail_link ? 1u : 0u;
        const bool itself = (cand.name == my_name) & (cand.tick == my_tick);
        bool take = cand.tick != kReplaced;
        if (kDistinctNames) take &= cand.name != my_name;
        if (!kMirrored) take &= !(skip_self & itself);
        const Event* found = events + seq;  // its address; the event itself is read by the sink, if at all
        if (kMirrored) {
          out[0] = {&me, found};
          out[1] = {found, &me};
          out += take ? (itself ? 1 : 2) : 0;  // (e, e) once
        } else {
          out[0] = arrive_first ? Match{&me, found} : Match{found, &me};
          out += take ? 1 : 0;
        }
      }
      active = kept;
    }
    c.batch.commit(out);
  }

  void walk_chains(CompiledQuery& c, const Orientation& o, const Event& me, WindowStore& other) {
    if (c.residual_is_distinct_names || c.residual.empty()) {
      const bool names = c.residual_is_distinct_names;
      if (o.mirrored) {
        names ? walk_chains_fast<true, true>(c, o, me, other) : walk_chains_fast<true, false>(c, o, me, other);
      } else {
        names ? walk_chains_fast<false, true>(c, o, me, other) : walk_chains_fast<false, false>(c, o, me, other);
      }
      return;
    }
    const std::uint64_t tail_link = other.tail();  // a link is live if > tail (links are seq + 1)
    std::size_t active = chain_count;
    while (active > 0) {
      std::size_t kept = 0;
      for (std::size_t i = 0; i < active; ++i) {
        const std::uint64_t seq = chains[i] - 1;
        const Link& cand = other.link(seq);
        const std::uint64_t next = cand.previous_in_cell;
        consider(c, o, me, other, seq, cand);
        if (next > tail_link) chains[kept++] = next;
      }
      active = kept;
    }
  }

  void start_chain(WindowStore& other, std::uint64_t cell) {
    const std::uint64_t link = other.cell_link(cell);
    if (link > other.tail()) {
      chains[chain_count++] = link;
    } else {
      other.clear_occupied(cell);  // everything in this cell has expired
    }
  }

  // The same for a row's occupied cells, without a data-dependent branch: the head is appended and kept by
  // a conditional increment, and the occupancy bit is cleared (or kept) by a store either way.
  static std::size_t start_row_chains(WindowStore& other, std::uint64_t start, std::uint64_t bits, std::uint64_t* out,
                                      std::size_t n) {
    const std::uint64_t tail = other.tail();
    for (; bits != 0; bits &= bits - 1) {
      const std::uint64_t cell = start + static_cast<std::uint64_t>(std::countr_zero(bits));
      const std::uint64_t link = other.cell_link(cell);
      const bool live = link > tail;
      out[n] = link;
      n += live ? 1u : 0u;
      other.keep_occupied_if(cell, live);  // a cell whose events have all expired is cleared
    }
    return n;
  }

  void probe_spatial(CompiledQuery& c, const Orientation& o, const Event& e) {
    WindowStore& other = *stores[o.other_store];
    const Zone& z = config.zone;
    const auto base = static_cast<std::int64_t>(other.cell_of(e));
    const bool interior = z.contains(e.x + o.lo[0], e.y + o.lo[1], e.z + o.lo[2]) &&
                          z.contains(e.x + o.hi[0], e.y + o.hi[1], e.z + o.hi[2]);
    if (chains.size() < o.offsets.size()) chains.resize(o.offsets.size());  // at most one chain per offset
    chain_count = 0;
    if (interior && !o.rows.empty()) {
      std::size_t n = 0;
      for (const Orientation::Row& row : o.rows) {
        const auto start = static_cast<std::uint64_t>(base + row.delta);
        n = start_row_chains(other, start, other.bits_from(start) & row.mask, chains.data(), n);
      }
      chain_count = n;
    } else {
      for (const Offset& off : o.offsets) {
        if (!interior && !z.contains(e.x + off.dx, e.y + off.dy, e.z + off.dz)) continue;
        const auto cell = static_cast<std::uint64_t>(base + off.delta);
        if (other.maybe_occupied(cell)) start_chain(other, cell);
      }
    }
    walk_chains(c, o, e, other);
  }

  void probe_general(CompiledQuery& c, const Orientation& o, const Event& me) {
    const WindowStore& other = *stores[o.other_store];
    for (std::uint64_t s = other.tail(); s < other.head(); ++s) {
      const Link& cand = other.link(s);
      if (cand.tick == kReplaced || (o.skip_self && cand.name == me.name && cand.tick == me.tick)) continue;
      const Event* tuple[2] = {o.arrive == 0 ? &me : &other.event(s), o.arrive == 0 ? &other.event(s) : &me};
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
