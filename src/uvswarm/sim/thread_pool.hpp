// A fixed pool of worker threads for data-parallel loops. The threads take contiguous chunks of
// indices from a shared counter as they become free (agents' costs differ from tick to tick: the
// ones with a camera frame due render and decode it), and which thread runs which agent never
// changes a result: every agent's computation reads shared inputs and writes only its own outputs.
#pragma once

#include <atomic>
#include <condition_variable>
#include <algorithm>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace uvswarm::sim {

class ThreadPool {
 public:
  /// `threads` >= 1 (1: everything runs on the caller's thread).
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  /// Indices per chunk: about 8 chunks per thread (enough to even out unequal agents, few enough
  /// that the shared counter costs nothing next to an agent's tick).
  int chunk_size(int n) const { return std::max(1, n / (8 * size())); }

  /// Runs fn(begin, end) over [0, n) in chunks of chunk_size(n); returns when all are done.
  /// Type-erased without allocating (the step loop calls it every tick).
  template <class Fn>
  void parallel_for(int n, Fn&& fn) {
    using F = std::remove_reference_t<Fn>;
    run(n, [](void* ctx, int b, int e) { (*static_cast<F*>(ctx))(b, e); }, static_cast<void*>(&fn));
  }

 private:
  using Job = void (*)(void* ctx, int begin, int end);
  void run(int n, Job job, void* ctx);
  void worker();
  void take_chunks(Job job, void* ctx, int n);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  // The job is published by generation_ (release) and read after it (acquire). Between ticks the
  // threads spin briefly before they sleep: a tick is shorter than waking a sleeping thread.
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  int job_n_ = 0;
  std::atomic<int> next_{0};        ///< First index not yet taken.
  std::atomic<long> generation_{0};  ///< Jobs started.
  std::atomic<int> pending_{0};      ///< Workers still on the current job.
  std::atomic<bool> stop_{false};
};

}  // namespace uvswarm::sim
