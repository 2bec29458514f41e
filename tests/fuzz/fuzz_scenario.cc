// libFuzzer harness: the scenario loader on arbitrary bytes. Its contract:
// a ScenarioError (every problem named) or a config, never a crash, a hang,
// another exception, or undefined behaviour (built with ASan + UBSan).
#include <cstddef>
#include <cstdint>
#include <string>

#include "scenario/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml(reinterpret_cast<const char*>(data), size);
  try {
    safecell::scenario::LoadScenarioFromString(yaml, "fuzz.yaml", SAFECELL_SOURCE_DIR "/scenarios");
  } catch (const safecell::scenario::ScenarioError&) {
  }
  return 0;
}
