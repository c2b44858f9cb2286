// The swap schemes' share of FramePipeline (--composite binary-swap or radix-k): the rounds, whose
// time less their merges' is the redistribution phase, the merges as the composite phase, and the
// gather of the parts.
#include <algorithm>
#include <vector>

#include "deltacast/frame_loop.h"
#include "deltacast/node_model.h"
#include "deltacast/swap_composite.h"
#include "deltacast/timers.h"

namespace deltacast {

void FramePipeline::swap_and_gather(const Camera& camera, const LocalImage& local,
                                    FrameResult& result) {
  RankFrameRecord& rec = result.record;
  const std::vector<int> ranks = visibility_ranks(camera);
  comm_.barrier();
  SwapStats ss;
  SwapResult swapped;
  // Each round's merge is composite work: under SMPI the node's compute for it is injected right
  // after it, between the rounds, where it delays the next round's messages.
  double injected_s = 0.0;
  const auto after_merge = [&](const SwapRound& round) {
    if (options_.redistribution_only) return;  // the Sec. 5 program times the network alone
    RankFrameRecord merge;
    merge.unpacked_px = round.pixels_received;
    merge.over_px = round.over_px;
    merge.gather_packed_px = round.pixels_sent;  // the round's pieces packed, priced as packing
    merge.phase[static_cast<int>(Phase::Composite)] = round.merge;
    const double s = charged_compute_s(options_.node, Phase::Composite, merge);
    comm_.simulate_compute(s);
    injected_s += s;
  };
  {
    // The rounds: their time less their merges' is the redistribution (network) phase.
    const PhaseClock clock(comm_);
    const double start = comm_.now();
    swapped = swap_composite(comm_, local, regions_.screen(), ranks, options_.composite,
                             options_.wire_format, &ss, encoding(), after_merge);
    for (const SwapRound& round : ss.rounds) result.round_bytes_to.push_back(round.bytes_to);
    if (options_.emulate_network) hold_for_network(result.round_bytes_to, start + ss.merge.wall_s);
    const PhaseTime rounds = clock.elapsed();
    rec.phase[static_cast<int>(Phase::Redistribute)] = {rounds.cpu_s - ss.merge.cpu_s,
                                                        rounds.wall_s - ss.merge.wall_s};
  }
  rec.packed_px = ss.pixels_sent;
  record_redistribution(options_.node, ss, ss.messages_sent, rec);
  result.bytes_to = ss.bytes_to;
  if (options_.redistribution_only) return;
  {
    // The composite phase: the rounds' merges (time and counts), their packing and the gather's;
    // what the node model charges beyond the rounds' injected share is injected here.
    const PhaseClock clock(comm_);
    const auto c = static_cast<int>(Phase::Composite);
    rec.over_px = ss.over_px;
    rec.gather_packed_px = static_cast<std::uint64_t>(swapped.part.rect().area());
    rec.phase[c] = clock.elapsed();
    rec.phase[c].cpu_s += ss.merge.cpu_s;
    // With a cost model the rounds' packing too (a measured node's is in the rounds' CPU time).
    RankFrameRecord packing;
    packing.gather_packed_px = ss.pixels_sent;
    rec.charged_s[c] = charged_compute_s(options_.node, Phase::Composite, rec) +
                       charged_compute_s(options_.node, Phase::Composite, packing);
    comm_.simulate_compute(std::max(0.0, rec.charged_s[c] - injected_s));
    rec.phase[c].wall_s = clock.elapsed().wall_s + ss.merge.wall_s;
  }
  result.frame = timed_gather(rec, [&] {
    return gather_swap_parts(comm_, regions_.screen(), options_.composite, swapped, kRoot,
                             options_.wire_format, encoding());
  });
}

}  // namespace deltacast
