// Fuzz target: a results.json as `waco report` reads it (runner::ReadJsonFile)
// and renders it (runner::RenderReportHtml) for a run folder that holds only
// that file, so every picture it names is refused with a note, never read.
// Documented errors: std::runtime_error naming the file and the field.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "waco/runner/input_file.hpp"
#include "waco/runner/report.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  const std::string path = waco::fuzz::WriteInput("run/results.json", data, n);
  try {
    const nlohmann::json results = waco::runner::ReadJsonFile(path);
    waco::runner::RenderReportHtml(results, waco::fuzz::ScratchDir() + "/run", path);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
