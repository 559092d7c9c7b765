// Fuzz target: a scenario YAML through runner::LoadScenario (`waco run` and
// `waco validate`). The input is scenarios/fuzz_input.yaml of the scratch folder,
// whose other entries and ../scenes, ../robot_models are links into the source
// tree, so a shipped scenario (the seeds) loads as it does from scenarios/.

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "waco/runner/scenario.hpp"
#include "yaml_errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  static const bool linked = [] {
    waco::fuzz::MirrorSourceDir("scenarios", "scenarios", "fuzz_input.yaml");
    waco::fuzz::LinkSource("scenes", "scenes");
    waco::fuzz::LinkSource("robot_models", "robot_models");
    return true;
  }();
  (void)linked;
  const std::string path = waco::fuzz::WriteInput("scenarios/fuzz_input.yaml", data, n);
  waco::fuzz::ExpectYamlLoaderErrors([&] { waco::runner::LoadScenario(path); });
  return 0;
}
