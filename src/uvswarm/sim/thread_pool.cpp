#include "uvswarm/sim/thread_pool.hpp"

#include <chrono>

namespace uvswarm::sim {

namespace {

// How long a thread polls before it sleeps: longer than the gap between two parallel loops of a
// tick, about what waking a sleeping thread costs.
constexpr std::chrono::microseconds kSpin{50};

/// Polls `done()` for up to kSpin; true when it came true.
template <class Done>
bool spin_until(Done done) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (;;) {
    for (int i = 0; i < 64; ++i) {
      if (done()) return true;
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    if (std::chrono::steady_clock::now() >= until) return done();
  }
}

}  // namespace

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this] { worker(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true);
    generation_.fetch_add(1);
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run(int n, Job job, void* ctx) {
  const int parts = size();
  if (parts == 1 || n < 2) {
    if (n > 0) job(ctx, 0, n);
    return;
  }
  job_ = job;
  ctx_ = ctx;
  job_n_ = n;
  next_.store(0, std::memory_order_relaxed);
  pending_.store(parts - 1, std::memory_order_relaxed);
  {
    // Under the lock: a worker about to sleep either sees the new generation or is woken.
    std::lock_guard<std::mutex> lock(mutex_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_cv_.notify_all();
  take_chunks(job, ctx, n);  // The caller works too.
  if (!spin_until([this] { return pending_.load(std::memory_order_acquire) == 0; })) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
  }
}

void ThreadPool::take_chunks(Job job, void* ctx, int n) {
  const int chunk = chunk_size(n);
  for (;;) {
    const int begin = next_.fetch_add(chunk, std::memory_order_relaxed);
    if (begin >= n) return;
    job(ctx, begin, std::min(n, begin + chunk));
  }
}

void ThreadPool::worker() {
  long seen = 0;
  for (;;) {
    if (!spin_until([&] { return generation_.load(std::memory_order_acquire) != seen; })) {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return generation_.load(std::memory_order_acquire) != seen; });
    }
    seen = generation_.load(std::memory_order_acquire);
    if (stop_.load()) return;
    take_chunks(job_, ctx_, job_n_);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      done_cv_.notify_one();
    }
  }
}

}  // namespace uvswarm::sim
