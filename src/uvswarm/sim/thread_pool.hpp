// A fixed pool of worker threads for data-parallel loops. Work is split into contiguous chunks
// by index, so which thread runs which agent never changes a result: every agent's computation
// reads shared inputs and writes only its own outputs.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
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
  void parallel_for(int n, const std::function<void(int, int)>& fn);

 private:
  void worker(int index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
};

}  // namespace uvswarm::sim
