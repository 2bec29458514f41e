// libFuzzer harness: a mesh file of arbitrary bytes (the first byte picks
// the extension assimp is told: .obj, .stl, .dae, .glb, the shipped meshes'
// format) through twin::LoadMeshSet.
// Its contract: a MeshError naming the file, or closed meshes; never a crash
// or undefined behaviour.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "twin/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {".obj", ".stl", ".dae", ".glb"};
  const std::string path =
      "/tmp/safecell_fuzz_mesh_" + std::to_string(getpid()) + kExt[data[0] % 4];
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
  }
  try {
    safecell::twin::LoadMeshSet(path, "the fuzzed mesh");
  } catch (const safecell::twin::MeshError&) {
  }
  std::remove(path.c_str());
  return 0;
}
