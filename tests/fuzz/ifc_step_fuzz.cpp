// Fuzz target: IFC text through the STEP reader of common/ifc_file.hpp, in
// memory: StepFile::Parse, then ReadMetadata (IFC interpretation: storeys,
// products, relationships, units). Both document std::runtime_error; a string
// escape that DecodeString refuses is std::invalid_argument.

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_support.hpp"
#include "waco/common/ifc_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  namespace ifc = waco::common::ifc;
  try {
    const ifc::StepFile file = ifc::StepFile::Parse(waco::fuzz::AsText(data, n), "fuzz.ifc");
    ifc::ReadMetadata(file);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
