#include "perception/worker_pool.h"

#include <stdexcept>

namespace safecell::perception {

WorkerPool::WorkerPool(int workers) {
  threads_.reserve(static_cast<size_t>(std::max(workers, 0)));
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this, i] { Loop(i); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& t : threads_) t.join();
}

void WorkerPool::Run(int jobs, const std::function<void(int)>& f) {
  if (jobs <= 0) return;
  if (jobs - 1 > workers()) throw std::invalid_argument("WorkerPool::Run: more jobs than workers + 1");
  if (jobs > 1) {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &f;
    jobs_ = jobs;
    pending_ = jobs - 1;
    ++batch_;
  }
  if (jobs > 1) start_.notify_all();
  std::exception_ptr here;
  try {
    f(0);
  } catch (...) {
    here = std::current_exception();
  }
  if (jobs > 1) {
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    if (!here) here = error_;
    error_ = nullptr;
  }
  if (here) std::rethrow_exception(here);
}

void WorkerPool::Loop(int index) {
  long seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || batch_ != seen; });
      if (stop_) return;
      seen = batch_;
      if (index + 1 >= jobs_) continue;  // not needed in this batch
      job = job_;
    }
    std::exception_ptr error;
    try {
      (*job)(index + 1);
    } catch (...) {
      error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    if (error && !error_) error_ = error;
    if (--pending_ == 0) done_.notify_one();
  }
}

}  // namespace safecell::perception
