// WorkerPool: the render threads kept across frames (workers.h).
#include "workers.h"

#include <pthread.h>

#include <csignal>

#include "deltacast/clocks.h"

namespace deltacast::detail {

WorkerPool::WorkerPool(int threads) : local_(static_cast<std::size_t>(std::max(threads, 1))) {
  sigset_t terminating, previous;
  sigemptyset(&terminating);
  sigaddset(&terminating, SIGINT);
  sigaddset(&terminating, SIGTERM);
  // A thread starts with its creator's mask.
  ::pthread_sigmask(SIG_BLOCK, &terminating, &previous);
  for (std::size_t i = 1; i < local_.size(); ++i) threads_.emplace_back([this, i] { serve(i); });
  ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::serve(std::size_t index) {
  std::uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    if (index >= active_) continue;
    const Call call = call_;
    const void* work = work_;
    lock.unlock();
    RenderStats& s = local_[index].stats;
    const double cpu0 = thread_cpu_seconds();
    call(work, s);
    s.worker_cpu_s += thread_cpu_seconds() - cpu0;
    lock.lock();
    if (--pending_ == 0) done_.notify_one();
  }
}

void WorkerPool::run_step(int workers, Call call, const void* work, RenderStats& stats) {
  const std::lock_guard<std::mutex> step(step_);
  const std::size_t n = static_cast<std::size_t>(std::clamp(workers, 1, threads()));
  for (std::size_t i = 0; i < n; ++i) local_[i].stats = RenderStats();
  if (n > 1) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      call_ = call;
      work_ = work;
      active_ = n;
      pending_ = n - 1;
      ++generation_;
    }
    wake_.notify_all();
  }
  // The pool's threads read `work` until they are done, also when the calling thread's part
  // throws.
  struct WaitForPool {
    WorkerPool& pool;
    bool wait;
    ~WaitForPool() {
      if (!wait) return;
      std::unique_lock<std::mutex> lock(pool.mutex_);
      pool.done_.wait(lock, [&] { return pool.pending_ == 0; });
    }
  };
  {
    const WaitForPool wait{*this, n > 1};
    call(work, local_[0].stats);
  }
  for (std::size_t i = 0; i < n; ++i) stats.add(local_[i].stats);
}

}  // namespace deltacast::detail
