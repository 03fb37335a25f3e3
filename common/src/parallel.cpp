#include "pdm/common/parallel.h"

#include <algorithm>
#include <stdexcept>

namespace pdm {

WorkerPool::WorkerPool(int threads) {
  if (threads < 1) throw std::invalid_argument("WorkerPool: threads must be >= 1");
  workers_.reserve(static_cast<std::size_t>(threads - 1));
  for (int i = 1; i < threads; ++i)
    workers_.emplace_back([this] { worker_loop(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (auto& w : workers_)
    w.join();
}

// Takes chunks until none is left; the first exception is kept, the rest of the work still runs
// so that every index is visited exactly once or the call reports the failure.
void WorkerPool::run_chunks() {
  for (;;) {
    std::size_t begin = 0;
    {
      std::lock_guard lock(mutex_);
      if (next_ >= n_) return;
      begin = next_;
      next_ = std::min(n_, next_ + chunk_);
    }
    const std::size_t end = std::min(n_, begin + chunk_);
    for (std::size_t i = begin; i < end; ++i) {
      try {
        (*body_)(i);
      } catch (...) {
        std::lock_guard lock(mutex_);
        if (!error_) error_ = std::current_exception();
      }
    }
  }
}

void WorkerPool::worker_loop() {
  std::size_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      work_ready_.wait(lock, [&] { return stopping_ || generation_ != seen; });
      if (stopping_) return;
      seen = generation_;
      ++busy_workers_;
    }
    run_chunks();
    {
      std::lock_guard lock(mutex_);
      --busy_workers_;
    }
    work_done_.notify_one();
  }
}

void WorkerPool::parallel_for(std::size_t n, std::size_t chunk,
                              const std::function<void(std::size_t)>& body) {
  if (n == 0) return;
  std::lock_guard call(call_mutex_);
  {
    std::lock_guard lock(mutex_);
    body_ = &body;
    n_ = n;
    chunk_ = std::max<std::size_t>(1, chunk);
    next_ = 0;
    error_ = nullptr;
    ++generation_;
  }
  work_ready_.notify_all();
  run_chunks();
  std::exception_ptr error;
  {
    std::unique_lock lock(mutex_);
    // Every chunk is taken (next_ >= n_) once run_chunks returned; wait for the workers still in
    // one.
    work_done_.wait(lock, [&] { return busy_workers_ == 0; });
    body_ = nullptr;
    error = error_;
  }
  if (error) std::rethrow_exception(error);
}

void parallel_for(WorkerPool* pool, std::size_t n, std::size_t chunk, std::size_t min_parallel,
                  const std::function<void(std::size_t)>& body) {
  if (pool == nullptr || pool->threads() == 1 || n < min_parallel) {
    for (std::size_t i = 0; i < n; ++i)
      body(i);
    return;
  }
  pool->parallel_for(n, chunk, body);
}

}  // namespace pdm
