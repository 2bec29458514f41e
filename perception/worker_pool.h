#pragma once
// A fixed set of threads that run one batch of jobs at a time: Run(n, f)
// calls f(0) on the calling thread and f(1) ... f(n - 1) on the workers,
// and returns when every call has returned. The watchers run each due
// camera's frame as one job; threads made once instead of one per frame
// (3,000 thread starts in a 100 s run at 30 Hz) and no pool of OpenCV's
// spinning beside them.

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace safecell::perception {

class WorkerPool {
 public:
  explicit WorkerPool(int workers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int workers() const { return static_cast<int>(threads_.size()); }
  // f(0) here, f(j) for 0 < j < jobs on worker j - 1 (jobs - 1 <= workers());
  // the first exception a job throws is thrown here once all have returned.
  void Run(int jobs, const std::function<void(int)>& f);

 private:
  void Loop(int index);
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int jobs_ = 0;
  long batch_ = 0;   // batches started
  int pending_ = 0;  // workers still running the current batch
  bool stop_ = false;
  std::exception_ptr error_;  // a worker's job's, for Run to throw
};

}  // namespace safecell::perception
