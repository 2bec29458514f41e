#include "runner/snapshot.h"

#include <cmath>
#include <filesystem>

#include "sim/cell_simulation.h"
#include "twin/mesh_io.h"

namespace safecell::runner {

SnapshotInfo WriteSnapshot(const scenario::ScenarioConfig& config_in, double time, const std::string& out_path) {
  scenario::ScenarioConfig config = config_in;
  config.world_enabled = true;
  if (!(time >= 0.0 && time <= config.duration)) {
    throw scenario::ScenarioError(config.source, {"--time: must be in [0, duration = " + std::to_string(config.duration) + "] s"});
  }
  control::NullEventSink events;
  sim::CellSimulation sim(config, config.seed, &events);
  const long ticks = std::lround(time / config.time_step);
  for (long k = 0; k < ticks; ++k) {
    sim.Evaluate();
    sim.Advance();
  }
  sim.Evaluate();
  sim.PoseWorld();

  std::vector<twin::ColoredMesh> parts;
  SnapshotInfo info;
  info.time = sim.time();
  for (const twin::WorldBody& b : sim.world()->bodies()) {
    const twin::MeshSet posed = b.mesh.Transformed(b.X_WB);
    for (size_t i = 0; i < posed.parts.size(); ++i) {
      twin::ColoredMesh cm{posed.parts[i], b.rgb};
      cm.mesh.name = b.name + (posed.parts.size() > 1 ? "/" + posed.parts[i].name : "");
      info.triangles += static_cast<long>(cm.mesh.triangles.size());
      parts.push_back(std::move(cm));
    }
    ++info.bodies;
  }
  // Write beside the target and rename, so a failed export leaves nothing complete-looking.
  const std::filesystem::path out(out_path);
  const std::filesystem::path part = out.parent_path() / (out.stem().string() + ".part" + out.extension().string());
  if (!out.parent_path().empty()) std::filesystem::create_directories(out.parent_path());
  twin::WriteMeshes(part.string(), parts);
  std::filesystem::rename(part, out);
  return info;
}

}  // namespace safecell::runner
