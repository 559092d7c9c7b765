#include "waco/foxglove/json_schema.hpp"

#include <cmath>
#include <limits>

#include "waco/common/json_depth.hpp"
#include "waco/mcap/sink.hpp"

namespace waco::foxglove {

namespace {
constexpr std::uint64_t kNsPerS = 1000000000ULL;
constexpr std::size_t kMaxValueTextInError = 80;   // characters of a bad value quoted in an error

Json Described(Json schema, std::string_view description) {
  if (!description.empty()) schema["description"] = std::string(description);
  return schema;
}

// A value as it appears in an error, cut to a readable length.
std::string Quoted(const Json& value) {
  std::string text = value.dump();
  if (text.size() > kMaxValueTextInError) text = text.substr(0, kMaxValueTextInError) + "...";
  return text;
}
}  // namespace

Json NumberSchema(std::string_view description) {
  return Described({{"oneOf", {{{"type", "number"}}, {{"enum", {kNaNText, kInfinityText, kMinusInfinityText}}}}}},
                   description);
}

Json IntegerSchema(std::string_view description, std::int64_t minimum, std::uint64_t maximum) {
  return Described({{"type", "integer"}, {"minimum", minimum}, {"maximum", maximum}}, description);
}

Json StringSchema(std::string_view description) { return Described({{"type", "string"}}, description); }

Json BooleanSchema(std::string_view description) { return Described({{"type", "boolean"}}, description); }

Json FixedArraySchema(const Json& items, std::size_t count, std::string_view description) {
  return Described({{"type", "array"}, {"items", items}, {"minItems", count}, {"maxItems", count}}, description);
}

Json ArraySchema(const Json& items, std::string_view description) {
  return Described({{"type", "array"}, {"items", items}}, description);
}

Json NullableSchema(const Json& schema) { return {{"oneOf", {schema, {{"type", "null"}}}}}; }

Json EnumSchema(std::initializer_list<std::string_view> values, std::string_view description) {
  Json e = Json::array();
  for (std::string_view v : values) e.push_back(std::string(v));
  return Described({{"type", "string"}, {"enum", e}}, description);
}

Json ObjectSchema(std::string_view title, std::string_view description,
                  std::initializer_list<std::pair<std::string_view, Json>> properties) {
  Json props = Json::object();
  Json required = Json::array();
  for (const auto& [name, schema] : properties) {
    props[std::string(name)] = schema;
    required.push_back(std::string(name));
  }
  Json o = Described({{"type", "object"}, {"properties", props}, {"required", required}}, description);
  if (!title.empty()) o["title"] = std::string(title);
  return o;
}

Json TimeSchema(std::string_view description) {
  return ObjectSchema("time", description,
                      {{"sec", IntegerSchema("seconds", 0, std::numeric_limits<std::uint32_t>::max())},
                       {"nsec", IntegerSchema("nanoseconds", 0, kNsPerS - 1)}});
}

std::string SchemaText(Json schema) {
  schema["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  return schema.dump();
}

Json NumberJson(double v) {
  if (std::isnan(v)) return kNaNText;
  if (std::isinf(v)) return v > 0 ? kInfinityText : kMinusInfinityText;
  return v;
}

Json TimeJson(double t_s) {
  const std::uint64_t ns = mcap::ToNanoseconds(std::isfinite(t_s) ? t_s : 0.0);
  return {{"sec", ns / kNsPerS}, {"nsec", ns % kNsPerS}};
}

std::string MessageText(const Json& message) { return message.dump(); }

Json ParseMessage(std::string_view text, std::string_view message) {
  if (const auto deep = common::FindJsonNestingBeyond(text, kMaxMessageDepth))
    throw DecodeError(std::string(message) + ": nests deeper than " + std::to_string(kMaxMessageDepth) +
                      " levels at byte " + std::to_string(deep->byte));
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    throw DecodeError(std::string(message) + ": not JSON at byte " + std::to_string(e.byte) + ": " + e.what());
  }
}

Fields::Fields(const Json& object, std::string message, std::string path)
    : object_(object), message_(std::move(message)), path_(std::move(path)) {
  if (!object_.is_object()) Fail(path_.empty() ? "(message)" : path_, object_, "an object");
}

std::string Fields::PathOf(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

std::string Fields::Item(std::string_view key, std::size_t i) const {
  return PathOf(key) + "[" + std::to_string(i) + "]";
}

void Fields::Fail(const std::string& path, const Json& value, std::string_view expected) const {
  throw DecodeError(message_ + ": field '" + path + "' = " + Quoted(value) + ": expected " + std::string(expected));
}

bool Fields::Has(std::string_view key) const { return object_.find(key) != object_.end(); }

bool Fields::IsNull(std::string_view key) const {
  const auto it = object_.find(key);
  return it == object_.end() || it->is_null();
}

const Json& Fields::Get(std::string_view key) const {
  const auto it = object_.find(key);
  if (it == object_.end()) throw DecodeError(message_ + ": field '" + PathOf(key) + "' is missing");
  return *it;
}

double Fields::NumberAt(const Json& v, const std::string& path) const {
  if (v.is_number()) return v.get<double>();
  if (v.is_string()) {
    const auto& s = v.get_ref<const std::string&>();
    if (s == kNaNText) return std::numeric_limits<double>::quiet_NaN();
    if (s == kInfinityText) return std::numeric_limits<double>::infinity();
    if (s == kMinusInfinityText) return -std::numeric_limits<double>::infinity();
  }
  Fail(path, v, "a number (or \"NaN\", \"Infinity\", \"-Infinity\")");
}

double Fields::Number(std::string_view key) const { return NumberAt(Get(key), PathOf(key)); }

std::int64_t Fields::Int64At(const Json& v, const std::string& path) const {
  if (v.is_number_integer() && !(v.is_number_unsigned() &&
                                 v.get<std::uint64_t>() > std::uint64_t(std::numeric_limits<std::int64_t>::max())))
    return v.get<std::int64_t>();
  Fail(path, v, "an integer within int64");
}

std::int64_t Fields::Int64(std::string_view key) const { return Int64At(Get(key), PathOf(key)); }

std::uint64_t Fields::UInt(std::string_view key, std::uint64_t max) const {
  const Json& v = Get(key);
  if (v.is_number_unsigned() && v.get<std::uint64_t>() <= max) return v.get<std::uint64_t>();
  if (v.is_number_integer() && !v.is_number_unsigned() && v.get<std::int64_t>() >= 0 &&
      std::uint64_t(v.get<std::int64_t>()) <= max)
    return std::uint64_t(v.get<std::int64_t>());
  Fail(PathOf(key), v, "an integer within 0.." + std::to_string(max));
}

bool Fields::Bool(std::string_view key) const {
  const Json& v = Get(key);
  if (!v.is_boolean()) Fail(PathOf(key), v, "true or false");
  return v.get<bool>();
}

std::string Fields::String(std::string_view key) const {
  const Json& v = Get(key);
  if (!v.is_string()) Fail(PathOf(key), v, "a string");
  return v.get<std::string>();
}

Fields Fields::Object(std::string_view key) const { return Fields(Get(key), message_, PathOf(key)); }

const Json& Fields::Array(std::string_view key, std::size_t count) const {
  const Json& v = Get(key);
  if (!v.is_array()) Fail(PathOf(key), v, "an array");
  if (count != std::string::npos && v.size() != count)
    Fail(PathOf(key), v, "an array of " + std::to_string(count) + " items");
  return v;
}

}  // namespace waco::foxglove

namespace waco::foxglove {

void JsonWriter::Separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_) out_.push_back(',');
  first_ = false;
}

JsonWriter& JsonWriter::BeginObject() {
  Separate();
  out_.push_back('{');
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::EndObject() {
  out_.push_back('}');
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::BeginArray() {
  Separate();
  out_.push_back('[');
  first_ = true;
  return *this;
}

JsonWriter& JsonWriter::EndArray() {
  out_.push_back(']');
  first_ = false;
  return *this;
}

JsonWriter& JsonWriter::Key(std::string_view key) {
  Separate();
  out_.push_back('"');
  out_.append(key);
  out_.append("\":");
  after_key_ = true;
  return *this;
}

JsonWriter& JsonWriter::Number(double v) {
  if (!std::isfinite(v)) return RawString(std::isnan(v) ? kNaNText : v > 0 ? kInfinityText : kMinusInfinityText);
  Separate();
  constexpr std::size_t kMaxDoubleChars = 64;   // nlohmann's own number buffer size
  char buf[kMaxDoubleChars];
  char* end = nlohmann::detail::to_chars(buf, buf + sizeof(buf), v);
  out_.append(buf, static_cast<std::size_t>(end - buf));
  return *this;
}

JsonWriter& JsonWriter::Int(std::int64_t v) {
  Separate();
  out_.append(std::to_string(v));
  return *this;
}

JsonWriter& JsonWriter::UInt(std::uint64_t v) {
  Separate();
  out_.append(std::to_string(v));
  return *this;
}

JsonWriter& JsonWriter::Bool(bool v) {
  Separate();
  out_.append(v ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::Null() {
  Separate();
  out_.append("null");
  return *this;
}

JsonWriter& JsonWriter::String(std::string_view v) {
  constexpr unsigned char kFirstPrintable = 0x20, kLastAscii = 0x7e;
  bool plain = true;
  for (unsigned char c : v) plain = plain && c >= kFirstPrintable && c <= kLastAscii && c != '"' && c != '\\';
  if (plain) return RawString(v);   // the common case (statuses, names): nothing to escape
  Separate();
  // nlohmann's escaping (rare: device details, names); bytes that are not
  // UTF-8 become U+FFFD rather than an exception.
  out_.append(Json(std::string(v)).dump(-1, ' ', false, Json::error_handler_t::replace));
  return *this;
}

JsonWriter& JsonWriter::RawString(std::string_view text) {
  Separate();
  out_.push_back('"');
  out_.append(text);
  out_.push_back('"');
  return *this;
}

}  // namespace waco::foxglove
