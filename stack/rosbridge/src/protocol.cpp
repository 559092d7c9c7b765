#include "protocol.hpp"

#include <algorithm>
#include <cstdint>
#include <utility>

namespace waco::rosbridge::protocol {

namespace {

constexpr std::pair<StatusLevel, const char*> kLevelNames[] = {
    {StatusLevel::kInfo, "info"}, {StatusLevel::kWarning, "warning"}, {StatusLevel::kError, "error"},
    {StatusLevel::kNone, "none"}};

constexpr long kMaxCount = 1L << 30;   // larger counts (throttle_rate, queue_length, ...) are capped

// Whether the brackets of JSON text (outside strings) nest deeper than `limit`:
// copying or printing a deeply nested value recurses, so a client could
// overflow the stack; depth is checked before parsing.
bool NestedDeeperThan(const std::string& text, int limit) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return true;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return false;
}

std::string Field(const char* key) { return std::string("field '") + key + "'"; }

}  // namespace

const char* ToString(StatusLevel level) {
  for (const auto& [l, name] : kLevelNames)
    if (l == level) return name;
  return "?";
}

StatusLevel ParseStatusLevel(const std::string& name) {
  std::string allowed;
  for (const auto& [l, n] : kLevelNames) {
    if (name == n) return l;
    allowed += std::string(allowed.empty() ? "" : ", ") + n;
  }
  throw ProtocolError("level '" + name + "' is not one of: " + allowed);
}

void ParseFrame(const std::string& payload, bool is_text, int max_depth, Frame* frame) {
  if (!is_text) throw ProtocolError("binary frames are not supported (only JSON text, compression 'none')");
  if (NestedDeeperThan(payload, max_depth))
    throw ProtocolError("JSON nested deeper than " + std::to_string(max_depth) + " levels");
  try {
    frame->msg = json::parse(payload);
  } catch (const json::parse_error& e) {
    throw ProtocolError(std::string("malformed JSON: ") + e.what());
  }
  const json& msg = frame->msg;
  if (!msg.is_object()) throw ProtocolError(std::string("message must be a JSON object, got ") + msg.type_name());
  if (auto i = msg.find("id"); i != msg.end() && (i->is_string() || i->is_number())) frame->id = *i;
  auto op = msg.find("op");
  if (op == msg.end()) throw ProtocolError("missing field 'op'");
  if (!op->is_string()) throw ProtocolError(std::string("field 'op' must be a string, got ") + op->type_name());
  frame->op = op->get<std::string>();
}

std::string OptString(const json& m, const char* key, const std::string& fallback) {
  auto it = m.find(key);
  if (it == m.end() || it->is_null()) return fallback;
  if (!it->is_string()) throw ProtocolError(Field(key) + " must be a string, got " + it->type_name());
  return it->get<std::string>();
}

std::string ReqString(const json& m, const char* key) {
  auto it = m.find(key);
  if (it == m.end() || it->is_null()) throw ProtocolError(std::string("missing field '") + key + "'");
  std::string s = OptString(m, key);
  if (s.empty()) throw ProtocolError(Field(key) + " must not be empty");
  return s;
}

long OptCount(const json& m, const char* key) {
  auto it = m.find(key);
  if (it == m.end() || it->is_null()) return 0;
  if (it->is_number_unsigned())
    return static_cast<long>(std::min<std::uint64_t>(it->get<std::uint64_t>(), kMaxCount));
  if (it->is_number_integer()) {
    if (it->get<std::int64_t>() < 0) throw ProtocolError(Field(key) + " must be >= 0");
    return static_cast<long>(std::min<std::int64_t>(it->get<std::int64_t>(), kMaxCount));
  }
  if (it->is_number_float()) {
    const double v = it->get<double>();
    if (!(v >= 0.0)) throw ProtocolError(Field(key) + " must be >= 0");
    return static_cast<long>(std::min(v, static_cast<double>(kMaxCount)));
  }
  throw ProtocolError(Field(key) + " must be a number, got " + it->type_name());
}

const json& ReqObject(const json& m, const char* key) {
  auto it = m.find(key);
  if (it == m.end()) throw ProtocolError(std::string("missing field '") + key + "'");
  if (!it->is_object()) throw ProtocolError(Field(key) + " must be an object, got " + it->type_name());
  return *it;
}

json OptArgs(const json& m) {
  auto a = m.find("args");
  if (a == m.end() || a->is_null()) return json::object();
  if (a->is_object()) return *a;
  if (a->is_array() && a->empty()) return json::object();   // roslibpy and older clients send [] for no arguments
  throw ProtocolError(std::string("field 'args' must be an object, got ") + a->type_name());
}

std::string IdText(const json& id) { return id.is_string() ? id.get<std::string>() : id.dump(); }

std::string StatusFrame(StatusLevel level, const std::string& what, const json& id) {
  json st{{"op", "status"}, {"level", ToString(level)}, {"msg", what}};
  if (!id.is_null()) st["id"] = id;
  // error_handler_t::replace: a client's invalid UTF-8 echoed in `what` must not throw.
  return st.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string ServiceResponseFrame(const std::string& service, const json& values, bool result, const json& id) {
  json r{{"op", "service_response"}, {"service", service}, {"values", values}, {"result", result}};
  if (!id.is_null()) r["id"] = id;
  return r.dump();
}

std::string PublishFrame(const std::string& topic, const json& msg) {
  return json{{"op", "publish"}, {"topic", topic}, {"msg", msg}}.dump();
}

}  // namespace waco::rosbridge::protocol
