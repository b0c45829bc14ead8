// The CEP stage over MPI ranks (label mpi; under mpirun with 1 to 4 ranks): each rank runs the paper's three
// queries and the prediction sinks on its shard's zone, fed by HaloExchange with the events of its own
// planes and of its halo from its neighbours, and is compared tick by tick with one stage over the whole
// zone fed every event (run on every rank alike, from the same seeded walk): its watched events are the
// union's events its shard holds; per query, the matches whose first event lies in its own planes are the
// whole stage's; and every drone in its planes has the whole stage's hazards. Seeded drones, birds and
// static obstacles random-walk across the slabs' borders every tick, for longer than the windows.
// Exit 1 on a failure, naming the seed (argv[1], default 1).
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "swarmgrid/cep/prediction.hpp"
#include "swarmgrid/distributed/halo_exchange.hpp"

namespace {

using namespace swarmgrid;
using cep::Event;
using cep::NameId;
using cep::Tick;

int failures = 0;
std::uint64_t seed = 1;
int rank = 0;

void expect(bool ok, const std::string& what) {
  if (ok) return;
  ++failures;
  std::fprintf(stderr, "FAIL (rank %d, seed %llu): %s\n", rank, static_cast<unsigned long long>(seed), what.c_str());
}

using MatchKey = std::tuple<NameId, Tick, std::int32_t, std::int32_t, std::int32_t, NameId, Tick, std::int32_t, std::int32_t, std::int32_t>;

// A stage with the prediction sinks and the paper's three queries again, recording the matches of the
// tick whose first event lies in planes [own_z0, own_z1).
struct Instance {
  std::unique_ptr<cep::CepStage> stage;
  std::unique_ptr<cep::PredictionSinks> sinks;
  std::vector<std::vector<MatchKey>> matches = std::vector<std::vector<MatchKey>>(3);
  std::int32_t own_z0, own_z1;

  Instance(const cep::Zone& zone, std::int32_t z0, std::int32_t z1) : own_z0(z0), own_z1(z1) {
    stage = std::make_unique<cep::CepStage>(cep::StageConfig{zone, 50, 1u << 16});
    sinks = std::make_unique<cep::PredictionSinks>(*stage, nullptr);
    for (int listing = 1; listing <= 3; ++listing) {
      auto& out = matches[static_cast<std::size_t>(listing - 1)];
      stage->add_query(cep::parse_epl(cep::paper_query_text(listing)), [&out, this](const cep::MatchBatch& batch) {
        for (const cep::Match& m : batch.matches()) {
          if (m.a->z < own_z0 || m.a->z >= own_z1) continue;
          out.emplace_back(m.a->name, m.a->tick, m.a->x, m.a->y, m.a->z, m.b->name, m.b->tick, m.b->x, m.b->y, m.b->z);
        }
      });
    }
  }
  void tick(Tick t, std::span<const Event> events) {
    for (auto& m : matches) m.clear();
    stage->process_tick(t, events);
    sinks->publish();
    for (auto& m : matches) std::sort(m.begin(), m.end());
  }
};

struct Walker {
  NameId name;
  std::int32_t x, y, z;
};

std::tuple<int, NameId, std::int32_t, std::int32_t, std::int32_t> key(const Event& e) {
  return {static_cast<int>(e.type), e.name, e.x, e.y, e.z};
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  if (argc > 1) seed = std::strtoull(argv[1], nullptr, 10);
  int code = 0;
  {
    int ranks = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    const std::int32_t X = 12, Y = 10, Z = 7 * ranks + 3;
    const distributed::SlabDecomposition slabs(MPI_COMM_WORLD, lockgrid::GridShape(X, Y, static_cast<std::uint32_t>(Z)));
    rank = slabs.rank();
    const cep::Zone zone{X, Y, Z, 0, 0, 0};
    const auto own_z0 = static_cast<std::int32_t>(slabs.plane_begin(rank)), own_z1 = static_cast<std::int32_t>(slabs.plane_end(rank));
    Instance whole(zone, own_z0, own_z1);
    const std::int32_t reach = cep::ShardPlan::reach_of(*whole.stage, 6);
    distributed::HaloExchange halo(slabs, reach);
    Instance mine(halo.shard().zone, own_z0, own_z1);
    // The same walk on every rank: one generator, one seed.
    std::mt19937_64 rng(seed);
    auto place = [&](NameId n) {
      return Walker{n, static_cast<std::int32_t>(rng() % X), static_cast<std::int32_t>(rng() % Y), static_cast<std::int32_t>(rng() % static_cast<std::uint64_t>(Z))};
    };
    std::vector<Walker> drones, birds, statics;
    for (NameId n = 0; n < 60u * static_cast<NameId>(ranks); ++n) drones.push_back(place(n));
    for (NameId n = 0; n < 15u * static_cast<NameId>(ranks); ++n) birds.push_back(place(n));
    for (NameId n = 0; n < 20u * static_cast<NameId>(ranks); ++n) statics.push_back(place(n));
    auto step = [&](Walker& w) {
      const int axis = static_cast<int>(rng() % 3);
      const int dir = rng() % 2 ? 1 : -1;
      std::int32_t& v = axis == 0 ? w.x : axis == 1 ? w.y : w.z;
      v = std::clamp(v + dir, 0, (axis == 0 ? X : axis == 1 ? Y : Z) - 1);
    };
    std::vector<Event> watched;
    std::uint64_t compared = 0, hazards = 0;
    for (Tick t = 0; t < 45 && failures == 0; ++t) {
      std::vector<Event> all, own;
      for (const Walker& d : drones) all.push_back(Event::of(cep::DroneLocEvent{d.name, d.x, d.y, d.z, 50 * static_cast<std::int64_t>(t)}, t));
      for (const Walker& b : birds) all.push_back(Event::of(cep::MObsEvent{b.name, b.x, b.y, b.z, 50 * static_cast<std::int64_t>(t)}, t));
      for (std::size_t s = t * 4; s < std::min<std::size_t>(statics.size(), t * 4 + 4); ++s) {
        all.push_back(Event::of(cep::SObsEvent{statics[s].name, statics[s].x, statics[s].y, statics[s].z}, t));
      }
      for (const Event& e : all) {
        if (slabs.owner_of_plane(static_cast<std::uint32_t>(e.z)) == rank) own.push_back(e);  // what this rank's sensors report
      }
      halo.exchange(own, watched);
      // What the rank watches: the union's events in its shard's zone.
      std::vector<Event> expected;
      for (const Event& e : all) {
        if (halo.shard().zone.contains(e.x, e.y, e.z)) expected.push_back(e);
      }
      auto by_key = [](const Event& a, const Event& b) { return key(a) < key(b); };
      std::vector<Event> got = watched;
      std::sort(got.begin(), got.end(), by_key);
      std::sort(expected.begin(), expected.end(), by_key);
      expect(got.size() == expected.size() && std::equal(got.begin(), got.end(), expected.begin(), [](const Event& a, const Event& b) { return key(a) == key(b); }),
             "tick " + std::to_string(t) + ": " + std::to_string(got.size()) + " events watched, " + std::to_string(expected.size()) + " in the shard's zone");
      whole.tick(t, all);
      mine.tick(t, watched);
      for (std::size_t q = 0; q < 3; ++q) {
        expect(mine.matches[q] == whole.matches[q], "listing " + std::to_string(q + 1) + ", tick " + std::to_string(t) + ": " +
                                                        std::to_string(mine.matches[q].size()) + " matches in the rank's planes, the whole stage " +
                                                        std::to_string(whole.matches[q].size()));
        compared += whole.matches[q].size();
      }
      const auto a = whole.sinks->current(), b = mine.sinks->current();
      for (const Walker& d : drones) {
        if (d.z < own_z0 || d.z >= own_z1) continue;
        const auto x = a->for_drone(d.name), y = b->for_drone(d.name);
        expect(std::equal(x.begin(), x.end(), y.begin(), y.end()), "tick " + std::to_string(t) + ": drone " + std::to_string(d.name) + "'s hazards differ");
        hazards += x.size();
      }
      for (Walker& d : drones) {
        if (rng() % 3 != 0) step(d);
      }
      for (Walker& w : birds) step(w);
    }
    std::uint64_t totals[2] = {compared, hazards}, sums[2] = {0, 0};
    MPI_Allreduce(totals, sums, 2, MPI_UINT64_T, MPI_SUM, slabs.comm());
    expect(sums[0] > 1000 && sums[1] > 100, "the walk made too few matches to mean something");
    int all_failures = 0;
    MPI_Allreduce(&failures, &all_failures, 1, MPI_INT, MPI_SUM, slabs.comm());
    if (rank == 0 && all_failures == 0) {
      std::printf("ok   halo exchange, %d ranks: 45 ticks, %llu matches and %llu hazards as one stage's, %llu bytes sent by rank 0\n", ranks,
                  static_cast<unsigned long long>(sums[0]), static_cast<unsigned long long>(sums[1]), static_cast<unsigned long long>(halo.bytes_sent()));
    }
    code = all_failures == 0 ? 0 : 1;
  }
  MPI_Finalize();
  return code;
}
