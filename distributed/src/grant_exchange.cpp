// The lock table by request and grant (grant_exchange.hpp).
#include "swarmgrid/distributed/grant_exchange.hpp"

#include <stdexcept>
#include <string>

namespace swarmgrid::distributed {

namespace {

using lockgrid::OwnerWord;

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("GrantExchange: ") + what + " failed (MPI error " + std::to_string(rc) + ")");
}

}  // namespace

GrantExchange::GrantExchange(const SlabDecomposition& slabs) : slabs_(slabs) {
  const std::uint32_t planes = slabs.plane_end(slabs.rank()) - slabs.plane_begin(slabs.rank());
  if (planes > 0) shard_ = std::make_unique<lockgrid::LockGrid>(lockgrid::GridShape(slabs.shape().x(), slabs.shape().y(), planes));
}

GrantExchange::Ticket GrantExchange::post(Op op, lockgrid::CellIndex cell, lockgrid::DroneId d) {
  if (!shape().contains(cell)) throw std::out_of_range("cell " + std::to_string(cell) + " is outside the zone " + shape().to_string());
  if (fresh_) {
    ops_.clear();
    fresh_ = false;
  }
  ops_.push_back({op, cell, d});
  return ops_.size() - 1;
}

void GrantExchange::exchange() {
  if (fresh_) ops_.clear();  // nothing posted since the last exchange: an empty batch
  const int ranks = slabs_.ranks();
  const auto R = static_cast<std::size_t>(ranks);
  // The operations grouped by owner, in post order within each (a counting sort), 3 words each.
  std::vector<int> send_count(R, 0), send_at(R + 1, 0), recv_count(R, 0), recv_at(R + 1, 0);
  std::vector<int> owner(ops_.size());
  for (std::size_t i = 0; i < ops_.size(); ++i) {
    owner[i] = slabs_.owner_of(ops_[i].cell);
    send_count[static_cast<std::size_t>(owner[i])] += 1;
  }
  check(MPI_Alltoall(send_count.data(), 1, MPI_INT, recv_count.data(), 1, MPI_INT, slabs_.comm()), "MPI_Alltoall");
  for (std::size_t r = 0; r < R; ++r) {
    send_at[r + 1] = send_at[r] + send_count[r];
    recv_at[r + 1] = recv_at[r] + recv_count[r];
  }
  std::vector<std::uint32_t> out(3 * ops_.size()), in(3 * static_cast<std::size_t>(recv_at[R]));
  std::vector<int> fill(send_at.begin(), send_at.end() - 1), slot(ops_.size());
  for (std::size_t i = 0; i < ops_.size(); ++i) {
    const int k = fill[static_cast<std::size_t>(owner[i])]++;
    slot[i] = k;
    out[3 * static_cast<std::size_t>(k)] = static_cast<std::uint32_t>(ops_[i].op);
    out[3 * static_cast<std::size_t>(k) + 1] = static_cast<std::uint32_t>(ops_[i].cell - slabs_.first_cell(owner[i]));
    out[3 * static_cast<std::size_t>(k) + 2] = ops_[i].drone;
  }
  std::vector<int> send3(R), at3(R), recv3(R), rat3(R);
  for (std::size_t r = 0; r < R; ++r) {
    send3[r] = 3 * send_count[r];
    at3[r] = 3 * send_at[r];
    recv3[r] = 3 * recv_count[r];
    rat3[r] = 3 * recv_at[r];
    if (static_cast<int>(r) != slabs_.rank()) bytes_sent_ += 4u * static_cast<std::uint64_t>(send3[r]);
  }
  check(MPI_Alltoallv(out.data(), send3.data(), at3.data(), MPI_UINT32_T, in.data(), recv3.data(), rat3.data(), MPI_UINT32_T, slabs_.comm()),
        "MPI_Alltoallv");
  // Applied in (origin rank, post order) order: the receive buffer's order.
  std::vector<OwnerWord> grant(static_cast<std::size_t>(recv_at[R]));
  for (std::size_t k = 0; k < grant.size(); ++k) {
    const auto op = static_cast<Op>(in[3 * k]);
    const lockgrid::CellIndex cell = in[3 * k + 1];
    const lockgrid::DroneId d = in[3 * k + 2];
    switch (op) {
      case Op::acquire: {
        const lockgrid::AcquireResult r = shard_->try_acquire(cell, d);
        grant[k] = r.acquired ? lockgrid::kFreeWord : r.holder.word();
        break;
      }
      case Op::release:
        grant[k] = shard_->release(cell, d) == lockgrid::ReleaseResult::released ? lockgrid::word_of(d) : shard_->owner(cell).word();
        break;
      case Op::owner: grant[k] = shard_->owner(cell).word(); break;
      case Op::mark_obstacle: grant[k] = shard_->mark_static_obstacle(cell).word(); break;
    }
  }
  std::vector<OwnerWord> back(ops_.size());
  check(MPI_Alltoallv(grant.data(), recv_count.data(), recv_at.data(), MPI_UINT32_T, back.data(), send_count.data(), send_at.data(), MPI_UINT32_T,
                      slabs_.comm()),
        "MPI_Alltoallv");
  for (std::size_t r = 0; r < R; ++r) {
    if (static_cast<int>(r) != slabs_.rank()) bytes_sent_ += 4u * static_cast<std::uint64_t>(recv_count[r]);
  }
  results_.resize(ops_.size());
  for (std::size_t i = 0; i < ops_.size(); ++i) results_[i] = back[static_cast<std::size_t>(slot[i])];
  fresh_ = true;
}

lockgrid::AcquireResult GrantExchange::acquired(Ticket t) const {
  const OwnerWord before = results_.at(t);
  if (before == lockgrid::kFreeWord) return {true, lockgrid::Owner::drone(ops_.at(t).drone)};
  return {false, lockgrid::Owner{before}};
}

lockgrid::ReleaseResult GrantExchange::released(Ticket t) const {
  return results_.at(t) == lockgrid::word_of(ops_.at(t).drone) ? lockgrid::ReleaseResult::released : lockgrid::ReleaseResult::not_held_by_caller;
}

}  // namespace swarmgrid::distributed
