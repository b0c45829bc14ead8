// `pibt`: PIBT (Okumura et al., baselines/pibt.hpp), a central planner, in the same World with the same
// sensing and auditor. It plans centrally, so the run's mode and threads do not apply (it reports
// deterministic, 1 thread), nor do the lock table and its checks.
#include "swarmgrid/approaches/approach.hpp"
#include "swarmgrid/baselines/pibt.hpp"

namespace swarmgrid::approaches {

namespace {

using runtime::Cell;

// What the swarm senses reaches the planner directly (it has no CEP stage): static obstacles stay known,
// birds block their cell and every cell they can enter next, this tick.
class PibtPilot final : public runtime::Pilot {
 public:
  explicit PibtPilot(const runtime::Scenario& s) : planner_(s.shape(), s.starts, s.destinations, s.seed) {}
  void sensed(std::uint32_t, const std::vector<cep::Event>& events, const std::vector<Cell>& positions,
              const std::vector<bool>& flying) override {
    birds_reach_.clear();
    for (const cep::Event& e : events) {
      if (e.type == cep::StreamType::SObsEvent) planner_.add_static_obstacle({e.x, e.y, e.z});
      if (e.type != cep::StreamType::MObsEvent) continue;
      birds_reach_.push_back({e.x, e.y, e.z});
      for (const Cell& step : lockgrid::kFaceSteps) birds_reach_.push_back({e.x + step.x, e.y + step.y, e.z + step.z});
    }
    planner_.set_blocked_this_tick(birds_reach_);
    planner_.set_positions(positions, flying);
  }
  // The loop moves only the flying drones; PIBT leaves the others where they are anyway.
  void decide(std::uint32_t, std::vector<Cell>& next) override { next = planner_.step(); }

 private:
  baselines::Pibt planner_;
  std::vector<Cell> birds_reach_;
};

class Pibt final : public Approach {
 public:
  std::string_view name() const noexcept override { return "pibt"; }
  std::string_view summary() const noexcept override {
    return "PIBT (Okumura et al.): a central planner with priority inheritance, given the same sensing";
  }
  std::unique_ptr<runtime::Pilot> pilot(const runtime::Scenario& s, const runtime::RunConfig&) const override {
    return std::make_unique<PibtPilot>(s);
  }
};

}  // namespace

std::unique_ptr<Approach> make_pibt() { return std::make_unique<Pibt>(); }

}  // namespace swarmgrid::approaches
