// Fuzz target: a site YAML through sim::LoadSite (every scenario's `site:`). The
// input is site/site.yaml of the scratch folder, beside links to the meshes of
// scenes/hall and scenes/house, so both shipped sites (the seeds) load.

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "waco/sim/site.hpp"
#include "yaml_errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  static const bool linked = [] {
    waco::fuzz::MirrorSourceDir("scenes/hall", "site", "site.yaml");
    waco::fuzz::MirrorSourceDir("scenes/house", "site", "site.yaml");
    return true;
  }();
  (void)linked;
  const std::string path = waco::fuzz::WriteInput("site/site.yaml", data, n);
  waco::fuzz::ExpectYamlLoaderErrors([&] { waco::sim::LoadSite(path); });
  return 0;
}
