// libFuzzer harness: a URDF file of arbitrary bytes through urdfdom and the
// chain built from it (twin::RobotModel). Its contract: a ModelError naming
// the file, or a model; never a crash or undefined behaviour.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "twin/mesh.h"
#include "twin/robot_model.h"

// The file is written where the worker URDF's relative mesh paths
// (../meshes/...) resolve: DIR/worker/fuzz.urdf beside DIR/meshes -> the
// project's meshes, so the seed's chain and meshes are really built.
std::string UrdfPath() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("safecell_fuzz_urdf_" + std::to_string(getpid()));
  fs::create_directories(dir / "worker");
  std::error_code ec;
  fs::create_directory_symlink(SAFECELL_SOURCE_DIR "/assets/meshes", dir / "meshes", ec);
  return (dir / "worker" / "fuzz.urdf").string();
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = UrdfPath();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    safecell::twin::RobotModel::FromUrdfFile(path);
  } catch (const safecell::twin::ModelError&) {
  } catch (const safecell::twin::MeshError&) {
  }
  return 0;
}
