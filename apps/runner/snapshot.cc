#include "runner/snapshot.h"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include "sim/cell_simulation.h"
#include "twin/mesh_io.h"

namespace safecell::runner {

SnapshotInfo WriteSnapshot(const scenario::ScenarioConfig& config_in, double time, const std::string& out_path) {
  namespace fs = std::filesystem;
  const fs::path out(out_path);
  const std::string ext = out.extension().string();
  if (ext != ".glb" && ext != ".gltf" && ext != ".obj" && ext != ".dae" && ext != ".stl") {
    throw scenario::ScenarioError(config_in.source, {"--out: '" + out_path + "' needs one of the extensions .glb, .gltf, "
                                                     ".obj, .dae, .stl (got '" + ext + "')"});
  }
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
  // Written into a partial folder beside the target under its final name
  // (a .gltf names its buffer NAME.bin from it), read back and counted
  // (assimp's exporter does not report a full disk), then moved into place:
  // a failed export leaves nothing complete-looking.
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  fs::create_directories(dir);
  const fs::path staging = dir / ("." + out.filename().string() + ".partial-" + std::to_string(getpid()));
  fs::remove_all(staging);
  fs::create_directory(staging);
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } cleanup{staging};
  const fs::path staged = staging / out.filename();
  twin::WriteMeshes(staged.string(), parts);
  const long read_back = twin::CountTrianglesInFile(staged.string());
  if (read_back != info.triangles) {
    throw std::runtime_error("writing '" + out_path + "' failed: it reads back with " + std::to_string(read_back) +
                             " of " + std::to_string(info.triangles) + " triangles (disk full?)");
  }
  for (const auto& e : fs::directory_iterator(staging)) fs::rename(e.path(), dir / e.path().filename());
  return info;
}

}  // namespace safecell::runner
