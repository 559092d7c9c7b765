#pragma once
// The server's message layer (private to waco_rosbridge): a client's frame read
// into a JSON object and its fields, with the errors a status message carries;
// the status levels; the frames the server sends. Pure functions, any thread.

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace waco::rosbridge::protocol {

using nlohmann::json;

// A request refused; what() becomes the status message's `msg`.
struct ProtocolError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Status message levels, least severe first. As a client's level (set_level),
// a status below it is not sent; kNone sends none.
enum class StatusLevel { kInfo, kWarning, kError, kNone };
inline constexpr StatusLevel kDefaultStatusLevel = StatusLevel::kError;   // the protocol's default
const char* ToString(StatusLevel level);                                   // "info", ...
// Throws ProtocolError naming the value and the allowed ones.
StatusLevel ParseStatusLevel(const std::string& name);
inline bool Reaches(StatusLevel status, StatusLevel client_level) { return status >= client_level; }

// A client's text frame: the object, its `id` (a string or number; null when
// absent or of another type), its `op` and, for a call_service, its `service`.
struct Frame {
  json msg;
  json id;
  std::string op;
  std::string service;   // a string `service` of the top-level object ("" when none)
};
// Throws ProtocolError for a binary frame, nesting deeper than `max_depth`,
// malformed JSON, a non-object, a missing or non-string op. The id, op and
// service are set as soon as they are known, for the error reply to echo; for
// malformed JSON (a syntax error, or a number out of the range of a double such
// as 1e999: JSON has no NaN or Inf) they are those read before the error, and
// the message names the field where it is, e.g.
// "malformed JSON at 'args.task.position_m[0]': number overflow parsing '1e999'".
void ParseFrame(const std::string& payload, bool is_text, int max_depth, Frame* frame);

// Whether two secrets are equal, in a time that depends only on the length of
// `expected` (not on where they differ).
bool SameSecret(const std::string& given, const std::string& expected);

// Field readers; each throws ProtocolError naming the field.
std::string OptString(const json& m, const char* key, const std::string& fallback = "");
std::string ReqString(const json& m, const char* key);   // present, a string, not empty
long OptCount(const json& m, const char* key);           // a whole number >= 0 (capped at 2^30); 0 when absent
const json& ReqObject(const json& m, const char* key);   // present and an object
json OptArgs(const json& m);   // call_service `args`: an object, or [] / null / absent for none

std::string IdText(const json& id);   // a string id as is, a number as JSON text

// Frames the server sends, serialized.
std::string StatusFrame(StatusLevel level, const std::string& what, const json& id);
std::string ServiceResponseFrame(const std::string& service, const json& values, bool result, const json& id);
std::string PublishFrame(const std::string& topic, const json& msg);

}  // namespace waco::rosbridge::protocol
