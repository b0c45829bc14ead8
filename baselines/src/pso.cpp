#include "swarmgrid/baselines/pso.hpp"

#include <algorithm>
#include <limits>

#include <Eigen/Core>

namespace swarmgrid::baselines {

namespace {

struct Evaluated {
  Path path;
  std::uint32_t blocked = 0;
  double fitness = 0;
};

Evaluated evaluate(const KnownMap& map, const Cell& start, const Cell& goal, const Eigen::VectorXd& x,
                   double blocked_weight) {
  const auto w = static_cast<std::size_t>(x.size() / 3);
  std::vector<Eigen::Vector3d> points;
  points.reserve(w + 2);
  points.push_back(centre(start));
  for (std::size_t i = 0; i < w; ++i) points.push_back(x.segment<3>(static_cast<Eigen::Index>(3 * i)));
  points.push_back(centre(goal));
  Evaluated e;
  e.path = polyline_to_path(map.shape(), points);
  remove_loops(e.path);  // the path flown: its loops would be cut anyway
  for (std::size_t i = 1; i < e.path.size(); ++i) e.blocked += map.blocked(e.path[i]) ? 1u : 0u;
  e.fitness = static_cast<double>(moves(e.path)) + blocked_weight * e.blocked;
  return e;
}

}  // namespace

PsoResult PsoPlanner::plan(const KnownMap& map, const Cell& start, const Cell& goal, std::mt19937_64& rng) const {
  const GridShape& s = map.shape();
  const auto w = static_cast<Eigen::Index>(std::max<std::uint32_t>(params_.waypoints, 1));
  const Eigen::Index dim = 3 * w;
  Eigen::VectorXd lo(dim), hi(dim), vmax(dim);
  const Eigen::Vector3d side(s.x(), s.y(), s.z());
  for (Eigen::Index i = 0; i < w; ++i) {
    lo.segment<3>(3 * i).setZero();
    hi.segment<3>(3 * i) = side.array() - 1e-6;  // inside the zone: [0, side)
    vmax.segment<3>(3 * i) = params_.max_velocity * side;
  }
  const Eigen::Vector3d a = centre(start), b = centre(goal);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::size_t n = std::max<std::uint32_t>(params_.particles, 1);
  std::vector<Eigen::VectorXd> x(n, Eigen::VectorXd(dim)), v(n, Eigen::VectorXd::Zero(dim)), pbest(n);
  std::vector<double> pfit(n);
  std::vector<std::uint32_t> pblocked(n);
  PsoResult r;
  Eigen::VectorXd best_so_far;
  std::size_t g = 0;
  for (std::uint32_t attempt = 0; attempt <= params_.restarts; ++attempt) {
    for (std::size_t p = 0; p < n; ++p) {
      v[p].setZero();
      if (p == 0 && attempt > 0) {
        x[p] = best_so_far;  // a restart keeps the best found so far
      } else {
        for (Eigen::Index i = 0; i < w; ++i) {
          const double f = static_cast<double>(i + 1) / static_cast<double>(w + 1);
          Eigen::Vector3d wp = a + f * (b - a);
          if (p % 2 == 1) {  // odd particles: scattered around the straight line
            for (int k = 0; k < 3; ++k) wp[k] += params_.spread * side[k] * gauss(rng);
          } else if (p > 0) {  // even particles but the first: uniform in the zone (particle 0 is the line)
            for (int k = 0; k < 3; ++k) wp[k] = side[k] * unit(rng);
          }
          x[p].segment<3>(3 * i) = wp;
        }
        x[p] = x[p].cwiseMax(lo).cwiseMin(hi);
      }
      pbest[p] = x[p];
      const Evaluated e = evaluate(map, start, goal, x[p], params_.blocked_weight);
      pfit[p] = e.fitness;
      pblocked[p] = e.blocked;
    }
    g = static_cast<std::size_t>(std::min_element(pfit.begin(), pfit.end()) - pfit.begin());
    if (attempt == 0) r.best_fitness.push_back(pfit[g]);  // the initial swarm's best
    for (std::uint32_t it = 0; it < params_.iterations; ++it) {
      const double inertia =
          params_.w_start + (params_.w_end - params_.w_start) * static_cast<double>(it) /
                                static_cast<double>(std::max<std::uint32_t>(params_.iterations - 1, 1));
      const Eigen::VectorXd gbest = pbest[g];
      for (std::size_t p = 0; p < n; ++p) {
        Eigen::VectorXd r1(dim), r2(dim);
        for (Eigen::Index i = 0; i < dim; ++i) {
          r1[i] = unit(rng);
          r2[i] = unit(rng);
        }
        v[p] = inertia * v[p] + params_.c1 * r1.cwiseProduct(pbest[p] - x[p]) +
               params_.c2 * r2.cwiseProduct(gbest - x[p]);
        v[p] = v[p].cwiseMax(-vmax).cwiseMin(vmax);
        x[p] = (x[p] + v[p]).cwiseMax(lo).cwiseMin(hi);
        const Evaluated e = evaluate(map, start, goal, x[p], params_.blocked_weight);
        if (e.fitness < pfit[p]) {
          pfit[p] = e.fitness;
          pblocked[p] = e.blocked;
          pbest[p] = x[p];
          if (e.fitness < pfit[g]) g = p;
        }
      }
      r.best_fitness.push_back(pfit[g]);
    }
    best_so_far = pbest[g];
    if (pblocked[g] == 0) break;  // a free path: no restart needed
  }
  Evaluated e = evaluate(map, start, goal, pbest[g], params_.blocked_weight);
  r.best = e.path;
  r.blocked_cells = e.blocked;
  if (e.blocked == 0 && is_valid_plan(map, e.path, start, goal)) r.path = std::move(e.path);
  return r;
}

}  // namespace swarmgrid::baselines
