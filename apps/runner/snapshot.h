#pragma once
// `safecell snapshot`: the posed cell at time T as a mesh file (glTF 2.0
// binary .glb, .gltf, OBJ or COLLADA, by extension) for any 3D viewer.

#include <string>

#include "scenario/scenario.h"

namespace safecell::runner {

struct SnapshotInfo {
  double time = 0.0;
  int bodies = 0;
  long triangles = 0;
};

// Runs the scenario (world on) to `time` and writes every body of the world,
// posed and coloured, to `out_path` (written as .part and renamed).
SnapshotInfo WriteSnapshot(const scenario::ScenarioConfig& config, double time, const std::string& out_path);

}  // namespace safecell::runner
