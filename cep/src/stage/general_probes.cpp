// The probes beyond the scan kernels (stage_impl.hpp): a spatial probe with residual conditions or of a
// unique window, candidate by candidate (probe_spatial), and the general path's nested loop over the other
// window (probe_general).
#include <algorithm>

#include "stage/row_run.hpp"
#include "stage/stage_impl.hpp"

namespace swarmgrid::cep {

void CepStage::Impl::consider(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other, std::uint64_t seq,
              NameId name, bool itself) {
  if (o.skip_self && itself) return;
  const Event* found = &other.event(seq);
  if (c.residual_is_distinct_names) {
    if (name == me.name) return;
  } else if (!c.residual.empty()) {
    const Event* tuple[2] = {o.arrive == 0 ? &me : found, o.arrive == 0 ? found : &me};
    for (std::int32_t r : c.residual) {
      if (evaluate(c.query, r, tuple) == 0) return;
    }
  }
  found_seqs.push_back(static_cast<std::uint32_t>(seq));
  found_matches += o.mirrored && !itself ? 2 : 1;
}

void CepStage::Impl::close_found(CompiledQuery& c, const Orientation& o, const Event& me, const WindowStore& other) {
  std::uint32_t* const out = c.batch.open(found_seqs.size());
  std::copy(found_seqs.begin(), found_seqs.end(), out);
  c.batch.close(&me, &other.ring(), o.run_flags(), found_seqs.size(), found_matches, other.tick_first());
  found_seqs.clear();
  found_matches = 0;
}

void CepStage::Impl::probe_spatial(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, const BlockPos& pos,
                   std::uint64_t my_seq, std::uint64_t horizon) {
  const RowProbe* first = o.probes.data() + o.probe_start[pos.cell];
  const RowProbe* last = o.probes.data() + o.probe_start[pos.cell + 1];
  const IndexColumns& all = other.entries();
  const std::uint32_t* const start = other.block_start();
  RowRun run;
  for (const RowProbe* probe = first; probe != last; ++probe) {
    if (!row_run(*probe, pos, grid, start, run)) continue;
    for (std::size_t i = run.first; i < run.end; ++i) {
      const BlockEntry cand = all.get(i);
      const unsigned in_row = static_cast<unsigned>(i >= run.split[0]) + static_cast<unsigned>(i >= run.split[1]) +
                              static_cast<unsigned>(i >= run.split[2]);
      // The cell's bits 6-7: the entry's window in a shared index (share_index).
      if ((cand.cell >> 6) != other.tag() || !((run.mask[in_row] >> (cand.cell & 63)) & 1u)) continue;
      const std::uint64_t seq = other.seq_of(cand.seq);
      if (seq >= horizon) continue;
      if (other.unique() && other.replaced_by(seq) < horizon) continue;  // replaced before I arrived
      consider(c, o, me, other, seq, cand.name, seq == my_seq);
    }
  }
  close_found(c, o, me, other);
}

void CepStage::Impl::probe_general(CompiledQuery& c, const Orientation& o, const WindowStore& other, const Event& me, std::uint64_t my_seq,
                   std::uint64_t horizon) {
  for (std::uint64_t s = other.tail(); s < horizon; ++s) {
    if (other.unique() && other.replaced_by(s) < horizon) continue;  // replaced before I arrived
    if (o.skip_self && s == my_seq) continue;
    const Event* tuple[2] = {o.arrive == 0 ? &me : &other.event(s), o.arrive == 0 ? &other.event(s) : &me};
    if (c.query.where < 0 || evaluate(c.query, c.query.where, tuple) != 0) {
      found_seqs.push_back(static_cast<std::uint32_t>(s));
      ++found_matches;
    }
  }
  close_found(c, o, me, other);
}

}  // namespace swarmgrid::cep
