// Runs the installed paper scenario for a few seconds through the library
// (scenario::LoadScenario, runner::RunScenario) and prints its verdict.
//   consumer OUT_DIR
#include <cstdio>
#include <exception>

#include "runner/run.h"
#include "scenario/scenario.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer OUT_DIR\n");
    return 2;
  }
  try {
    const auto config = safecell::scenario::LoadScenario(SAFECELL_DATA_DIR "/scenarios/paper.yaml",
                                                         {{"duration", "3"}});
    safecell::runner::RunOptions options;
    options.out_dir = argv[1];
    const auto summary = safecell::runner::RunScenario(config, options);
    std::printf("consumer: %s ran %.1f s, %ld ticks, verdict %s\n", summary.scenario.c_str(), summary.duration_s,
                summary.ticks, summary.verdict.pass ? "PASS" : "FAIL");
    return summary.ticks > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
