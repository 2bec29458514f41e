// The watchers' worker pool: each job of a batch runs once, on its own
// thread, batch after batch; a job's exception reaches the caller.
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>

#include "perception/worker_pool.h"

namespace safecell::perception {
namespace {

TEST(WorkerPool, RunsEachJobOnceOnItsOwnThreadBatchAfterBatch) {
  WorkerPool pool(3);
  for (int jobs = 1; jobs <= 4; ++jobs) {
    for (int batch = 0; batch < 200; ++batch) {
      std::vector<int> ran(static_cast<size_t>(jobs), 0);
      std::vector<std::thread::id> on(static_cast<size_t>(jobs));
      pool.Run(jobs, [&](int j) {
        ++ran[static_cast<size_t>(j)];
        on[static_cast<size_t>(j)] = std::this_thread::get_id();
      });
      for (int j = 0; j < jobs; ++j) ASSERT_EQ(ran[static_cast<size_t>(j)], 1) << "job " << j << " of " << jobs;
      EXPECT_EQ(on[0], std::this_thread::get_id());  // job 0 on the caller
      EXPECT_EQ(std::set<std::thread::id>(on.begin(), on.end()).size(), static_cast<size_t>(jobs));
    }
  }
}

TEST(WorkerPool, AJobsExceptionReachesTheCallerAfterTheBatch) {
  WorkerPool pool(1);
  std::atomic<int> finished{0};
  EXPECT_THROW(pool.Run(2,
                        [&](int j) {
                          if (j == 1) throw std::runtime_error("camera 1 failed");
                          ++finished;
                        }),
               std::runtime_error);
  EXPECT_EQ(finished.load(), 1);
  // The pool still works.
  pool.Run(2, [&](int) { ++finished; });
  EXPECT_EQ(finished.load(), 3);
  EXPECT_THROW(pool.Run(3, [](int) {}), std::invalid_argument);  // more jobs than threads
}

}  // namespace
}  // namespace safecell::perception
