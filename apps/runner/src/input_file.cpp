#include "waco/runner/input_file.hpp"

#include "waco/common/io.hpp"
#include "waco/common/json_depth.hpp"

namespace waco::runner {

namespace {

std::string Cut(const std::string& s, std::size_t max_chars) {
  return s.size() <= max_chars ? s : s.substr(0, max_chars) + "...";
}

// Refuses nesting deeper than kMaxJsonDepth, counted before the (recursive)
// parser and its error messages see the document.
void CheckDepth(const std::string& text, const std::string& path) {
  if (const auto excess = common::FindJsonNestingBeyond(text, kMaxJsonDepth))
    throw InputFileError(path, "line " + std::to_string(excess->line) + ", byte " + std::to_string(excess->byte) +
                                   ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) +
                                   " levels (the limit for input files)");
}

}  // namespace

std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes) {
  try {
    return common::ReadInputFile(path, max_bytes);   // regular files only, within the cap, never blocking
  } catch (const std::runtime_error& e) {
    const std::string what = e.what(), prefix = path + ": ";
    throw InputFileError(path, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  const std::string text = ReadInputFile(path, kMaxJsonFileBytes);
  CheckDepth(text, path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // The parser's message quotes the last token read, which can be long.
    throw InputFileError(path, "not valid JSON: " + Cut(e.what(), 2 * kMaxDumpChars));
  }
}

std::string ShortDump(const nlohmann::json& v, std::size_t max_chars) {
  return Cut(v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace), max_chars);
}

}  // namespace waco::runner
