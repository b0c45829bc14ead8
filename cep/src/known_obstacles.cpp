#include "swarmgrid/cep/known_obstacles.hpp"

#include "swarmgrid/cep/epl.hpp"

namespace swarmgrid::cep {

std::string_view KnownObstacleFeed::query_text() noexcept {
  return "select O.obstacleName as oName, O.x as oX, O.y as oY, O.z as oZ from SObsEvent.win:time(1 sec) O";
}

KnownObstacleFeed::KnownObstacleFeed(CepStage& stage) {
  stage.add_query(parse_epl(query_text(), "known_obstacles.epl"), [this](const MatchBatch& b) {
    if (b.first_of_tick() || b.tick() != tick_) fresh_.clear();
    tick_ = b.tick();
    for (const Match& m : b.matches()) fresh_.push_back({m.a->x, m.a->y, m.a->z});
  });
}

std::span<const CellXYZ> KnownObstacleFeed::fresh(Tick t) const noexcept {
  if (t != tick_) return {};
  return fresh_;
}

}  // namespace swarmgrid::cep
