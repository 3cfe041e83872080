#pragma once
// WorkerPool: a fixed set of threads that split a row range per call. Per-frame
// filters keep one pool for their lifetime, so no thread is created per frame.

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace daasim {

class WorkerPool {
 public:
  // num_threads <= 1: everything runs on the calling thread, no threads are made.
  explicit WorkerPool(int num_threads = 1);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int num_threads() const { return num_threads_; }

  // Calls fn(begin, end) on disjoint contiguous chunks covering [0, n), one per thread
  // (the caller takes the first), and returns when all are done.
  void ParallelFor(int n, const std::function<void(int begin, int end)>& fn);

  // Calls fn(i) for every i in [0, n), each thread taking the next unclaimed i until none
  // is left, so a slower core (a vCPU the host is also using) ends up with fewer items
  // instead of holding everyone up. Callers that combine per-item results do so in item
  // order, so results do not depend on which thread ran what.
  void ParallelForEach(int n, const std::function<void(int i)>& fn);

  // How many pieces to cut `rows` rows into for ParallelForEach: one on one thread, else
  // kStripsPerThread per thread (at most `rows`), so that a thread held up by the host
  // leaves its share to the others.
  static constexpr int kStripsPerThread = 4;
  int StripCount(int rows) const {
    const int wanted = num_threads_ == 1 ? 1 : kStripsPerThread * num_threads_;
    return rows < 1 ? 1 : (rows < wanted ? rows : wanted);
  }

 private:
  void WorkerLoop(int index);

  int num_threads_;
  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::atomic<int> next_item_{0};  // ParallelForEach's next unclaimed item
};

}  // namespace daasim
