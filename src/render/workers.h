// Internal to deltacast::render: the threads of one render.
#pragma once

#include <algorithm>
#include <cstddef>
#include <functional>
#include <thread>
#include <vector>

#include "deltacast/clocks.h"
#include "deltacast/ray_caster.h"

namespace deltacast::detail {

// Runs work(stats) on `workers` threads, the calling one among them, each with stats of its own,
// and adds those into `stats`, with the CPU time of the threads started here in worker_cpu_s (the
// calling thread's own is its caller's to measure). `work` shares out the items itself.
// Each thread's stats sit in cache lines of their own: the counters are bumped at every ray, and
// two threads' counters in one line would send it back and forth between the cores.
template <class Work>
void run_workers(int workers, const Work& work, RenderStats& stats) {
  struct alignas(64) OwnLine {
    RenderStats stats;
  };
  workers = std::max(workers, 1);
  std::vector<OwnLine> local(static_cast<std::size_t>(workers));
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) {
    pool.emplace_back(
        [&work](RenderStats& s) {
          const double cpu0 = thread_cpu_seconds();
          work(s);
          s.worker_cpu_s += thread_cpu_seconds() - cpu0;
        },
        std::ref(local[static_cast<std::size_t>(t)].stats));
  }
  work(local[0].stats);
  for (std::thread& t : pool) t.join();
  for (const OwnLine& l : local) stats.add(l.stats);
}

}  // namespace deltacast::detail
