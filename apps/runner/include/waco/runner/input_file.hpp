#pragma once
// Reading the files `waco check` and `waco report` are given (results.json, a
// reference, the pictures a results.json names) within stated limits, so a
// hostile or broken file is an error naming it, never a crash or an unbounded
// read: only regular files, at most a size cap, JSON nested at most
// kMaxJsonDepth levels (checked on the bytes before nlohmann's parser sees them).

#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace waco::runner {

constexpr std::size_t kMaxJsonDepth = 128;                 // arrays and objects; results.json needs < 10
constexpr std::uintmax_t kMaxJsonFileBytes = 64u << 20;    // a long run's results.json is ~2 MB
constexpr std::size_t kMaxDumpChars = 200;                 // a JSON value quoted in a message

// What() is "<path>: <reason>".
class InputFileError : public std::runtime_error {
 public:
  InputFileError(const std::string& path, const std::string& reason)
      : std::runtime_error(path + ": " + reason), reason(reason) {}
  std::string reason;  // without the path, e.g. "not a regular file (a FIFO)"
};

// The bytes of `path`. Throws InputFileError when it cannot be opened, is not a
// regular file (a FIFO, a device, a directory: checked without reading or
// blocking) or holds more than `max_bytes`.
std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes);

// The JSON document in `path`: ReadInputFile with kMaxJsonFileBytes, then a scan
// refusing nesting deeper than kMaxJsonDepth (naming line and byte offset), then
// parsing. Throws InputFileError; a syntax error's message says "not valid JSON".
nlohmann::json ReadJsonFile(const std::string& path);

// `v` as JSON text cut to `max_chars` (marked "..."), for error messages.
std::string ShortDump(const nlohmann::json& v, std::size_t max_chars = kMaxDumpChars);

}  // namespace waco::runner
