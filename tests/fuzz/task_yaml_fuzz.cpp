// Fuzz target: a task file through task_interface::LoadTaskFile (a scenario's
// `task_file:`).

#include <cstddef>
#include <cstdint>

#include "fuzz_support.hpp"
#include "waco/task_interface/tasks.hpp"
#include "yaml_errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  const std::string path = waco::fuzz::WriteInput("tasks.yaml", data, n);
  waco::fuzz::ExpectYamlLoaderErrors([&] { waco::task_interface::LoadTaskFile(path); });
  return 0;
}
