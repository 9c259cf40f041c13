// A fixed pool of worker threads for data-parallel loops. Work is split into contiguous chunks
// by index, so which thread runs which agent never changes a result: every agent's computation
// reads shared inputs and writes only its own outputs.
#pragma once

#include <condition_variable>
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

  /// Runs fn(begin, end) over [0, n) split in size() chunks; returns when all are done.
  /// Type-erased without allocating (the step loop calls it every tick).
  template <class Fn>
  void parallel_for(int n, Fn&& fn) {
    using F = std::remove_reference_t<Fn>;
    run(n, [](void* ctx, int b, int e) { (*static_cast<F*>(ctx))(b, e); }, static_cast<void*>(&fn));
  }

 private:
  using Job = void (*)(void* ctx, int begin, int end);
  void run(int n, Job job, void* ctx);
  void worker(int index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  Job job_ = nullptr;
  void* ctx_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

}  // namespace uvswarm::sim
