// Internal to deltacast::render: the threads of one renderer, kept across its frames.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

#include "deltacast/ray_caster.h"

namespace deltacast::detail {

// threads - 1 threads started once (with SIGINT and SIGTERM blocked, whatever the starting
// thread's mask: the process's signals go to its main thread only) and woken for each parallel
// step; the calling thread works as one of them. Joined when the pool is destroyed.
// A thread done with a step watches for the next one for kSpin before it sleeps, and the calling
// thread done with its part watches for the others' end as long before it sleeps: a frame's
// steps follow each other within tens of microseconds, about what a sleeping thread takes to
// wake. The watching is not counted in worker_cpu_s.
class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(threads_.size()) + 1; }

  // Runs work(stats) on min(workers, threads()) threads (at least one), the calling one among
  // them, each with stats of its own, and adds those into `stats`, with the CPU time the pool's
  // threads spent in `work` in worker_cpu_s (the calling thread's own is its caller's to measure).
  // `work` shares out the items itself. One step at a time: a second caller waits.
  template <class Work>
  void run(int workers, const Work& work, RenderStats& stats) {
    const auto call = [](const void* w, RenderStats& s) { (*static_cast<const Work*>(w))(s); };
    run_step(workers, call, &work, stats);
  }

 private:
  using Call = void (*)(const void*, RenderStats&);
  // Each thread's stats sit in cache lines of their own: the counters are bumped at every ray,
  // and two threads' counters in one line would send it back and forth between the cores.
  struct alignas(64) OwnLine {
    RenderStats stats;
  };

  static constexpr std::chrono::microseconds kSpin{50};

  void run_step(int workers, Call call, const void* work, RenderStats& stats);
  void serve(std::size_t index);
  // Waits up to kSpin, without sleeping, for done() to turn true; returns it.
  template <class Done>
  static bool watch(const Done& done);

  std::vector<std::thread> threads_;
  std::vector<OwnLine> local_;  // [0] the calling thread's, [i] threads_[i - 1]'s
  std::mutex step_;             // held through a step
  std::mutex mutex_;            // guards what follows
  std::condition_variable wake_, done_;
  std::atomic<std::uint64_t> generation_{0};  // bumped per step
  std::size_t active_ = 0;                    // the step's threads, the calling one included
  std::atomic<std::size_t> pending_{0};       // pool threads of the step not yet done
  Call call_ = nullptr;
  const void* work_ = nullptr;
  std::atomic<bool> stop_{false};
};

// pool->run, or work(stats) on the calling thread alone without a pool.
template <class Work>
void run_workers(WorkerPool* pool, int workers, const Work& work, RenderStats& stats) {
  if (pool) {
    pool->run(workers, work, stats);
    return;
  }
  RenderStats local;
  work(local);
  stats.add(local);
}

}  // namespace deltacast::detail
