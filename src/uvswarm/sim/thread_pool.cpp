#include "uvswarm/sim/thread_pool.hpp"

namespace uvswarm::sim {

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { worker(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::run(int n, Job job, void* ctx) {
  const int parts = size();
  if (parts == 1 || n < 2) {
    job(ctx, 0, n);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = job;
    ctx_ = ctx;
    job_n_ = n;
    pending_ = parts - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  job(ctx, 0, n / parts);  // The caller takes chunk 0.
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
  job_ = nullptr;
}

void ThreadPool::worker(int index) {
  long seen = 0;
  for (;;) {
    Job job;
    void* ctx;
    int n;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      ctx = ctx_;
      n = job_n_;
    }
    const int parts = size();
    const long begin = static_cast<long>(n) * index / parts, end = static_cast<long>(n) * (index + 1) / parts;
    job(ctx, static_cast<int>(begin), static_cast<int>(end));
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

}  // namespace uvswarm::sim
