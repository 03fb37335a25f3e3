#pragma once
// A small pool of worker threads that sleep (on a condition variable) while there is no work.
//
// Why not an OpenMP parallel loop: libgomp's idle threads spin for a while at the end of every
// parallel region before they sleep, and the wait policy can only be set from the environment
// before the program starts. With a parallel region per frame, on a machine whose cores are busy
// with other processes, the spinning threads took the cores the real work needed (threads = 2
// measured slower than 1). The pool's threads never spin: they block until work is handed out,
// and the calling thread works too. docs/runtime-api.md "Threads" has the measurements.
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace pdm {

class WorkerPool {
 public:
  /// `threads` >= 1 in total, the caller included: threads - 1 workers are started.
  explicit WorkerPool(int threads);
  ~WorkerPool();  ///< stops the workers and joins them
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls body(i) once for every i in [0, n), handing out `chunk` consecutive indices at a time
  /// to whichever thread is free (dynamic schedule); returns when all calls are done. The first
  /// exception thrown by `body` is rethrown here after the others finished. Calls from several
  /// threads at once are serialised. Not re-entrant from inside `body`.
  void parallel_for(std::size_t n, std::size_t chunk, const std::function<void(std::size_t)>& body);

 private:
  void worker_loop();
  void run_chunks();

  std::vector<std::thread> workers_;
  std::mutex call_mutex_;  // one parallel_for at a time
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  const std::function<void(std::size_t)>* body_ = nullptr;
  std::size_t n_ = 0;
  std::size_t chunk_ = 1;
  std::size_t next_ = 0;        // guarded by mutex_
  std::size_t generation_ = 0;  // incremented per parallel_for
  int busy_workers_ = 0;
  bool stopping_ = false;
  std::exception_ptr error_;
};

/// body(i) for i in [0, n): serially when `pool` is null, has one thread or n < min_parallel;
/// otherwise on the pool.
void parallel_for(WorkerPool* pool, std::size_t n, std::size_t chunk, std::size_t min_parallel,
                  const std::function<void(std::size_t)>& body);

}  // namespace pdm
