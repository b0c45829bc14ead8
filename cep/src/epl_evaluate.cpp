// The value of a parsed query's expression on a tuple of events (epl.hpp, evaluate): the semantics the
// stage's compiled plans and the reference evaluator share.
#include <utility>

#include "swarmgrid/cep/epl.hpp"

namespace swarmgrid::cep {

std::int64_t evaluate(const Query& q, std::int32_t i, const Event* const* tuple) noexcept {
  const ExprNode& n = q.nodes[static_cast<std::size_t>(i)];
  switch (n.kind) {
    case ExprKind::integer: return n.value;
    case ExprKind::property: return tuple[n.alias] ? property_value(*tuple[n.alias], n.property) : 0;
    case ExprKind::negate: return -evaluate(q, n.a, tuple);
    case ExprKind::add: return evaluate(q, n.a, tuple) + evaluate(q, n.b, tuple);
    case ExprKind::subtract: return evaluate(q, n.a, tuple) - evaluate(q, n.b, tuple);
    case ExprKind::equal: return evaluate(q, n.a, tuple) == evaluate(q, n.b, tuple);
    case ExprKind::not_equal: return evaluate(q, n.a, tuple) != evaluate(q, n.b, tuple);
    case ExprKind::less: return evaluate(q, n.a, tuple) < evaluate(q, n.b, tuple);
    case ExprKind::less_equal: return evaluate(q, n.a, tuple) <= evaluate(q, n.b, tuple);
    case ExprKind::greater: return evaluate(q, n.a, tuple) > evaluate(q, n.b, tuple);
    case ExprKind::greater_equal: return evaluate(q, n.a, tuple) >= evaluate(q, n.b, tuple);
    case ExprKind::in_range: {
      const std::int64_t v = evaluate(q, n.a, tuple);
      std::int64_t lo = evaluate(q, n.b, tuple), hi = evaluate(q, n.c, tuple);
      bool lo_in = n.low_inclusive, hi_in = n.high_inclusive;
      if (lo > hi) {  // as Esper does: the bounds swapped, each keeping its own bracket
        std::swap(lo, hi);
        std::swap(lo_in, hi_in);
      }
      return (lo_in ? v >= lo : v > lo) && (hi_in ? v <= hi : v < hi);
    }
    case ExprKind::logical_and: return evaluate(q, n.a, tuple) && evaluate(q, n.b, tuple);
    case ExprKind::logical_or: return evaluate(q, n.a, tuple) || evaluate(q, n.b, tuple);
    case ExprKind::logical_not: return !evaluate(q, n.a, tuple);
  }
  return 0;
}

}  // namespace swarmgrid::cep
