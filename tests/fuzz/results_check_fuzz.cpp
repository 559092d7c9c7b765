// Fuzz target: a results.json as `waco check` reads it (runner::ReadJsonFile:
// size and depth limits, then nlohmann's parser) and compares it
// (runner::CheckResults). The document is checked against the committed
// reference of scenarios/reference/smoke.json, and used as its own reference too,
// so the same bytes exercise both the results' lookups and the reference's
// parsing. Documented errors: InputFileError (std::runtime_error) and
// ReferenceError (std::invalid_argument); a raw nlohmann exception escaping is
// a bug.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "waco/runner/check.hpp"
#include "waco/runner/input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  static const nlohmann::json reference =
      waco::runner::ReadJsonFile(std::string(WACO_SOURCE_DIR) + "/scenarios/reference/smoke.json");
  const std::string path = waco::fuzz::WriteInput("results.json", data, n);
  nlohmann::json results;
  try {
    results = waco::runner::ReadJsonFile(path);
  } catch (const std::runtime_error&) {
    return 0;
  }
  try {
    waco::runner::CheckResults(results, reference);
    waco::runner::CheckResults(results, results);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
