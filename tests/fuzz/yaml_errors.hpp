#pragma once
// The errors the YAML loaders document (a fuzz target catches these and only
// these): common::ConfigError naming file, line, field and value (a
// std::runtime_error), std::runtime_error for files and meshes, and
// std::invalid_argument from a Params::Validate. A raw yaml-cpp exception is
// not an error report (no file, no field): it aborts the target, as does any
// other exception type, so libFuzzer records the input.

#include <yaml-cpp/exceptions.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace waco::fuzz {

template <class F>
void ExpectYamlLoaderErrors(F&& load) {
  try {
    load();
  } catch (const YAML::Exception& e) {
    std::fprintf(stderr, "fuzz: a raw yaml-cpp exception escaped the loader: %s\n", e.what());
    std::abort();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace waco::fuzz
