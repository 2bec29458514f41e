// The sweep over MPI ranks (OpenMPI): `mpirun -np R safecell sweep ...`.
// Dynamic assignment: rank 0 hands out run indices one at a time, so a slow
// run never stalls a rank; each rank, rank 0 included (on a thread of its
// own), runs one run at a time and sends its row back with its next request.
// Rank 0 writes sweep.csv and sweep.html: the same rows as the threaded
// sweep for the same seed (wall time aside). The ranks share DIR (a shared
// filesystem on a cluster); only rank 0 calls MPI from more than one place
// (its main thread: MPI_THREAD_FUNNELED).
#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core/utility.hpp>

#include "sweep/sweep.h"

namespace safecell::sweep {

namespace {

constexpr int kTagRequest = 1;  // worker -> rank 0: "" or the row of the run just done
constexpr int kTagAssign = 2;   // rank 0 -> worker: a run index, or -1: no more runs

void SendText(const std::string& text, int to, int tag) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// Rank 0 between requests: poll, and sleep 1 ms while nothing came, so
// that its own run thread keeps the core (a blocking receive spins).
bool ReceiveRequest(std::string* text, int* from) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return false;
  int count = 0;
  MPI_Get_count(&st, MPI_CHAR, &count);
  text->assign(static_cast<std::size_t>(count), '\0');
  MPI_Recv(text->data(), count, MPI_CHAR, st.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  *from = st.MPI_SOURCE;
  return true;
}

}  // namespace

bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"}) {
    if (std::getenv(v)) return true;
  }
  return false;
}

int RunSweepMpi(const SweepSpec& spec) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  cv::setNumThreads(1);

  // Rank 0 checks and prepares DIR; every rank learns whether it may go on.
  int prepared = 1;
  std::string why;
  if (rank == 0) {
    try {
      PrepareSweepFolder(spec);
    } catch (const SweepError& e) {
      prepared = 0;
      why = e.what();
    }
  }
  MPI_Bcast(&prepared, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (!prepared) {
    if (rank == 0) std::cerr << "safecell: sweep: " << why << "\n";
    MPI_Finalize();
    return 2;
  }
  std::vector<SweepRun> runs = PlanSweep(spec);  // the same plan on every rank

  if (rank != 0) {
    std::string row;
    for (;;) {
      SendText(row, 0, kTagRequest);
      int index = -1;
      MPI_Recv(&index, 1, MPI_INT, 0, kTagAssign, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (index < 0) break;
      SweepRun& r = runs[static_cast<std::size_t>(index)];
      ExecuteRun(spec, &r);
      row = EncodeRun(r);
    }
    MPI_Finalize();
    return 0;
  }

  std::mutex mutex;
  int next = 0;
  auto take = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return next < spec.runs ? next++ : -1;
  };
  SweepProgress progress(spec.runs, 0, spec.progress);
  std::thread local([&] {
    for (int i = take(); i >= 0; i = take()) {
      ExecuteRun(spec, &runs[static_cast<std::size_t>(i)]);
      progress.Done(runs[static_cast<std::size_t>(i)].ok);
    }
  });
  int active = size - 1;
  while (active > 0) {
    std::string text;
    int from = 0;
    if (!ReceiveRequest(&text, &from)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    if (!text.empty()) {
      SweepRun r = DecodeRun(text);
      const int i = r.index;
      runs[static_cast<std::size_t>(i)] = std::move(r);
      progress.Done(runs[static_cast<std::size_t>(i)].ok);
    }
    int index = take();
    MPI_Send(&index, 1, MPI_INT, from, kTagAssign, MPI_COMM_WORLD);
    if (index < 0) --active;
  }
  local.join();
  progress.Finish();
  const int status = FinishSweep(spec, runs, size);
  MPI_Finalize();
  return status;
}

}  // namespace safecell::sweep
