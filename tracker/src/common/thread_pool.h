// A small fixed thread pool for data-parallel loops over particles. Work is split into chunks
// claimed in any order; callers write results per index only, so the output never depends on
// the number of threads or the scheduling.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace shapetrack::tracker {

class ThreadPool {
 public:
  /// `threads` total including the caller; 0 = std::thread::hardware_concurrency().
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  /// Calls fn(begin, end) over [0, n) in chunks of about `grain` indices, on all threads.
  void ParallelFor(int n, int grain, const std::function<void(int, int)>& fn);

 private:
  void WorkerLoop();
  void RunChunks();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_;
  std::condition_variable done_cv_;
  bool stop_ = false;
  unsigned generation_ = 0;
  int busy_ = 0;
  // Current job.
  const std::function<void(int, int)>* fn_ = nullptr;
  int n_ = 0;
  int grain_ = 1;
  std::atomic<int> next_{0};
};

}  // namespace shapetrack::tracker
