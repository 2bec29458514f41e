#pragma once
// `safecell render`: what the watchers see. For each requested time, each
// watcher's image (with its sensor noise) as NAME_tT.png, plus debug images:
// the ground-truth instance mask (_mask), the depth (_depth, near = bright)
// and the detection drawn on the image (_overlay). With `video`, each
// watcher's whole run as NAME.avi (MJPG) at its frame rate.

#include <string>
#include <vector>

#include "scenario/scenario.h"
#include "sim/cell_simulation.h"

namespace safecell::runner {

struct RenderRequest {
  std::string out_dir;
  std::vector<double> times;  // s
  bool video = false;
  double video_duration = -1.0;  // s of the run to record; < 0: the scenario's duration
};

// Returns the files written.
std::vector<std::string> RenderWatchers(const scenario::ScenarioConfig& config, const RenderRequest& request);

// The cell at the run's minimum human clearance, rendered with the project's
// renderer from a viewpoint aimed at the closest pair (the pair in colour,
// the rest greyed, the witness points joined), written as a PNG. Returns
// false (and writes nothing) when the run has no known clearance.
bool WriteWorstClearanceImage(const sim::CellSimulation& sim, const std::string& path);

}  // namespace safecell::runner
