// The threaded sweep (RunSweep), the progress bar, and the end every sweep
// shares (FinishSweep: the results written, the summary line, the status).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "sweep/sweep.h"

namespace safecell::sweep {

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

SweepProgress::SweepProgress(int total, int already_done, bool enabled)
    : total_(total), done_(already_done), enabled_(enabled && isatty(STDERR_FILENO)), start_(Now()) {
  if (enabled_) Draw();
}

void SweepProgress::Done(bool ok) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++done_;
  ++ran_;
  if (!ok) ++failed_;
  if (enabled_) Draw();
}

void SweepProgress::Draw() {
  const int width = 30;
  const int filled = total_ > 0 ? width * done_ / total_ : width;
  const double elapsed = Now() - start_;
  const double rate = ran_ > 0 && elapsed > 0.0 ? ran_ / elapsed * 60.0 : 0.0;  // runs per minute
  std::string left = "--:--";
  if (rate > 0.0) {
    const long s = std::lround((total_ - done_) / rate * 60.0);
    char b[32];
    std::snprintf(b, sizeof(b), "%ld:%02ld", s / 60, s % 60);
    left = b;
  }
  std::fprintf(stderr, "\r[%s%s] %d/%d runs, %d failed, %.1f runs/min, %s left ", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done_, total_, failed_, rate, left.c_str());
  std::fflush(stderr);
}

void SweepProgress::Finish() {
  if (enabled_) std::fprintf(stderr, "\n");
}

int RunSweep(const SweepSpec& spec) {
  PrepareSweepFolder(spec);
  std::vector<SweepRun> runs = PlanSweep(spec);
  // Parallelism comes from the runs: each run on one thread (OpenCV's own
  // pool would oversubscribe the cores).
  cv::setNumThreads(1);
  const int jobs = spec.jobs > 0 ? spec.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  SweepProgress progress(spec.runs, 0, spec.progress);
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int i = next++; i < spec.runs; i = next++) {
      ExecuteRun(spec, &runs[static_cast<std::size_t>(i)]);
      progress.Done(runs[static_cast<std::size_t>(i)].ok);
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min(jobs, spec.runs); ++j) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  progress.Finish();
  return FinishSweep(spec, runs, 0);
}

int FinishSweep(const SweepSpec& spec, const std::vector<SweepRun>& runs, int ranks) {
  int failed = 0, resumed = 0;
  for (const SweepRun& r : runs) {
    failed += r.ok ? 0 : 1;
    resumed += r.resumed ? 1 : 0;
  }
  try {
    WriteSweepResults(spec, runs);
  } catch (const std::exception& e) {
    std::cerr << "safecell: sweep: the runs are in " << spec.out_dir << "/runs, but the results failed: " << e.what()
              << "\n";
    return 1;
  }
  const std::string on = ranks > 0 ? " on " + std::to_string(ranks) + " MPI ranks" : "";
  std::printf("safecell: sweep of %d runs%s (%d already complete, %d failed) in %s: sweep.csv, sweep.html\n", spec.runs,
              on.c_str(), resumed, failed, spec.out_dir.c_str());
  return failed > 0 ? 1 : 0;
}

}  // namespace safecell::sweep
