// WorkerPool: the render threads kept across frames (workers.h).
#include "workers.h"

#include <pthread.h>

#include <csignal>

#include <immintrin.h>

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

template <class Done>
bool WorkerPool::watch(const Done& done) {
  const auto end = std::chrono::steady_clock::now() + kSpin;
  for (;;) {
    for (int i = 0; i < 32; ++i) {
      if (done()) return true;
      _mm_pause();
    }
    if (std::chrono::steady_clock::now() >= end) return done();
  }
}

void WorkerPool::serve(std::size_t index) {
  std::uint64_t seen = 0;
  for (;;) {
    const auto woken = [&] {
      return stop_.load(std::memory_order_acquire) ||
             generation_.load(std::memory_order_acquire) != seen;
    };
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    if (!watch(woken)) {
      lock.lock();
      wake_.wait(lock, woken);
    } else {
      lock.lock();
    }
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
    // Released: the stats written above are the calling thread's to read once it sees zero.
    const bool last = pending_.fetch_sub(1, std::memory_order_release) == 1;
    lock.unlock();
    if (last) done_.notify_one();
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
      const auto done = [&] { return pool.pending_.load(std::memory_order_acquire) == 0; };
      if (watch(done)) return;
      std::unique_lock<std::mutex> lock(pool.mutex_);
      pool.done_.wait(lock, done);
    }
  };
  {
    const WaitForPool wait{*this, n > 1};
    call(work, local_[0].stats);
  }
  for (std::size_t i = 0; i < n; ++i) stats.add(local_[i].stats);
}

}  // namespace deltacast::detail
