#include "protocol.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

#include "waco/common/json_depth.hpp"

namespace waco::rosbridge::protocol {

namespace {

constexpr std::pair<StatusLevel, const char*> kLevelNames[] = {
    {StatusLevel::kInfo, "info"}, {StatusLevel::kWarning, "warning"}, {StatusLevel::kError, "error"},
    {StatusLevel::kNone, "none"}};

constexpr long kMaxCount = 1L << 30;   // larger counts (throttle_rate, queue_length, ...) are capped

// Where a JSON text stops parsing, for the error message: a SAX pass that
// tracks the path of the value being read (args.task.position_m[0]) and keeps
// the top-level op, id and service read before the error. Runs only after
// json::parse failed, on text whose depth is already bounded.
class ErrorLocator {
 public:
  bool null() { return Value(); }
  bool boolean(bool) { return Value(); }
  bool number_integer(json::number_integer_t v) { return Value(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return Value(json(v)); }
  bool number_float(json::number_float_t v, const std::string&) { return Value(json(v)); }
  bool string(std::string& v) { return Value(json(v)); }
  bool binary(json::binary_t&) { return Value(); }
  bool start_object(std::size_t) { return Open(false); }
  bool start_array(std::size_t) { return Open(true); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(std::string& k) {
    path_.back().key = k;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) { return false; }

  // The path of the value being read, e.g. "args.task.position_m[0]" ("" at the top level).
  std::string Where() const {
    std::string p;
    for (std::size_t i = 0; i < path_.size(); ++i) {
      const Level& l = path_[i];
      // The innermost array's failing element was not begun; an outer array's open one was.
      const bool innermost = i + 1 == path_.size();
      if (l.array) p += "[" + std::to_string(innermost || l.count == 0 ? l.count : l.count - 1) + "]";
      else if (!l.key.empty()) p += (p.empty() ? "" : ".") + l.key;
    }
    return p;
  }
  void FillFrame(Frame* frame) const {
    if (top_.count("id")) frame->id = top_.at("id");
    if (top_.count("op") && top_.at("op").is_string()) frame->op = top_.at("op").get<std::string>();
    if (top_.count("service") && top_.at("service").is_string())
      frame->service = top_.at("service").get<std::string>();
  }

 private:
  struct Level {
    bool array = false;
    std::string key;       // objects: the key being read
    std::size_t count = 0; // arrays: elements begun
  };
  void Begin() {
    if (!path_.empty() && path_.back().array) ++path_.back().count;
  }
  bool Value(const json& v = json()) {
    Begin();
    const bool top = path_.size() == 1 && !path_.back().array;
    const std::string& k = top ? path_.back().key : std::string();
    if (top && (k == "op" || k == "id" || k == "service") && (v.is_string() || v.is_number())) top_[k] = v;
    return true;
  }
  bool Open(bool array) {
    Begin();
    path_.push_back(Level{array, "", 0});
    return true;
  }
  bool Close() {
    path_.pop_back();
    return true;
  }
  std::vector<Level> path_;
  std::map<std::string, json> top_;   // the top-level op, id, service (strings or numbers)
};

// The ProtocolError for `payload`, which json::parse refused with `e`.
ProtocolError MalformedJson(const std::string& payload, const json::exception& e, Frame* frame) {
  ErrorLocator locator;
  json::sax_parse(payload, &locator);
  locator.FillFrame(frame);
  constexpr int kNumberOverflow = 406;   // nlohmann's out_of_range id for 1e999
  std::string what = "malformed JSON";
  if (const std::string where = locator.Where(); !where.empty()) what += " at '" + where + "'";
  if (e.id == kNumberOverflow) what += " (a number beyond the range of a double; JSON has no Inf or NaN)";
  return ProtocolError(what + ": " + e.what());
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
  if (const auto excess = common::FindJsonNestingBeyond(payload, static_cast<std::size_t>(max_depth)))
    throw ProtocolError("JSON nested deeper than " + std::to_string(max_depth) + " levels (at byte " +
                        std::to_string(excess->byte) + ")");
  try {
    frame->msg = json::parse(payload);
  } catch (const json::exception& e) {   // parse_error, and out_of_range for 1e999
    throw MalformedJson(payload, e, frame);
  }
  const json& msg = frame->msg;
  if (!msg.is_object()) throw ProtocolError(std::string("message must be a JSON object, got ") + msg.type_name());
  if (auto i = msg.find("id"); i != msg.end() && (i->is_string() || i->is_number())) frame->id = *i;
  auto op = msg.find("op");
  if (op == msg.end()) throw ProtocolError("missing field 'op'");
  if (!op->is_string()) throw ProtocolError(std::string("field 'op' must be a string, got ") + op->type_name());
  frame->op = op->get<std::string>();
  if (auto service = msg.find("service"); service != msg.end() && service->is_string())
    frame->service = service->get<std::string>();
}

bool SameSecret(const std::string& given, const std::string& expected) {
  // Every byte of `expected` is compared, whatever differs first.
  unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i)
    diff |= static_cast<unsigned char>(expected[i] ^ (i < given.size() ? given[i] : '\0'));
  return diff == 0;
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
