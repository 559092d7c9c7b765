#pragma once
// The pieces every JSON message of a run's log is made of (docs/logs.md,
// "Message encoding"): JSON Schema documents for the MCAP schema records
// (schema encoding "jsonschema", message encoding "json"), the convention for
// numbers JSON cannot hold, and field readers that refuse bad input naming
// the message, the field and the value.
//
// Numbers: a finite double is written as nlohmann's shortest round-trip text
// (tested bit for bit, -0.0 and subnormals included); NaN, +inf and -inf are
// written as the strings "NaN", "Infinity" and "-Infinity" (protobuf's JSON
// mapping), which decode back to a quiet NaN (the payload is not kept), +inf
// and -inf. Integers are written as JSON integers, exactly (int64 and uint64
// whole; JavaScript readers lose precision above 2^53, our decoders do not).
// Times inside messages are robot-clock seconds (t_s, doubles, exact);
// Foxglove's {sec, nsec} `timestamp` is only written where its schemas want it.
//
// Pure functions, any thread.
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include <nlohmann/json.hpp>

namespace waco::foxglove {

using Json = nlohmann::json;

inline constexpr const char* kSchemaEncoding = "jsonschema";
inline constexpr const char* kMessageEncoding = "json";
// The texts of the non-finite numbers.
inline constexpr const char* kNaNText = "NaN";
inline constexpr const char* kInfinityText = "Infinity";
inline constexpr const char* kMinusInfinityText = "-Infinity";
// Deepest nesting a decoder accepts (our messages nest at most 5 levels):
// checked on the bytes before the parser recurses.
inline constexpr std::size_t kMaxMessageDepth = 16;

// Bad message text: names the message (schema name), the field path and the value.
class DecodeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// --- JSON Schema documents -------------------------------------------------

// A number property that also takes the non-finite texts.
Json NumberSchema(std::string_view description);
Json IntegerSchema(std::string_view description, std::int64_t minimum, std::uint64_t maximum);
Json StringSchema(std::string_view description);
Json BooleanSchema(std::string_view description);
// `items` repeated exactly `count` times.
Json FixedArraySchema(const Json& items, std::size_t count, std::string_view description);
Json ArraySchema(const Json& items, std::string_view description);
// `schema` or JSON null (an absent optional).
Json NullableSchema(const Json& schema);
// A string property with these values only.
Json EnumSchema(std::initializer_list<std::string_view> values, std::string_view description);
// An object whose listed properties are all required; further properties are
// allowed (Foxglove's published schemas are extended so).
Json ObjectSchema(std::string_view title, std::string_view description,
                  std::initializer_list<std::pair<std::string_view, Json>> properties);
// Foxglove's time: {sec, nsec} (uint32 seconds, nanoseconds 0..999999999).
Json TimeSchema(std::string_view description);
// The document stored in the MCAP schema record: `schema` with "$schema"
// (draft 2020-12) added, as compact text.
std::string SchemaText(Json schema);

// --- Writing ---------------------------------------------------------------

// A double as a JSON number, or the non-finite text.
Json NumberJson(double v);
template <std::size_t N>
Json NumbersJson(const std::array<double, N>& v) {
  Json a = Json::array();
  for (double x : v) a.push_back(NumberJson(x));
  return a;
}
// Robot-clock seconds as Foxglove's {sec, nsec} (negative and non-finite
// times clamp to 0, as mcap::ToNanoseconds does).
Json TimeJson(double t_s);
// Compact JSON text of a message.
std::string MessageText(const Json& message);

// Appends compact JSON text to a string without building a document: the
// run's recorder writes tens of thousands of messages per second of wall time,
// each in about a microsecond this way. Numbers are printed as nlohmann's
// dump() prints them (its shortest round-trip digits, "-0.0", "1.0"), so the
// text equals MessageText of the same document. Keys are written as given
// (our keys are plain ASCII names); strings are escaped.
class JsonWriter {
 public:
  explicit JsonWriter(std::size_t reserve_bytes = 0) { out_.reserve(reserve_bytes); }
  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);
  JsonWriter& Number(double v);   // the non-finite texts for NaN and infinities
  JsonWriter& Int(std::int64_t v);
  JsonWriter& UInt(std::uint64_t v);
  JsonWriter& Bool(bool v);
  JsonWriter& Null();
  JsonWriter& String(std::string_view v);
  // `text` as it is: a value the caller made (e.g. Base64, which needs no escaping).
  JsonWriter& RawString(std::string_view text);
  // A string whose characters `append(std::string&)` appends in place, as
  // they are (e.g. Base64, which needs no escaping), without a copy.
  template <class Append>
  JsonWriter& StringAppendedBy(Append&& append) {
    Separate();
    out_.push_back('"');
    append(out_);
    out_.push_back('"');
    return *this;
  }
  template <std::size_t N>
  JsonWriter& Numbers(const std::array<double, N>& v) {
    BeginArray();
    for (double x : v) Number(x);
    return EndArray();
  }
  // The text so far (complete once every object and array is ended).
  std::string& text() { return out_; }

 private:
  void Separate();
  std::string out_;
  bool first_ = true;    // no value yet in the innermost object or array
  bool after_key_ = false;
};

// --- Reading ---------------------------------------------------------------

// Parses one message's text; throws DecodeError naming `message` (the schema
// name) and the byte where the text broke, or nested beyond kMaxMessageDepth.
Json ParseMessage(std::string_view text, std::string_view message);

// The fields of one JSON object, read with the path they sit at (e.g.
// "waco.Commands: wheels.velocity_radps[2]") in every error.
class Fields {
 public:
  // Throws DecodeError unless `object` is a JSON object.
  Fields(const Json& object, std::string message, std::string path = "");

  const Json& Get(std::string_view key) const;   // present (throws otherwise)
  bool Has(std::string_view key) const;
  bool IsNull(std::string_view key) const;        // absent or null
  double Number(std::string_view key) const;      // a number or a non-finite text
  std::int64_t Int64(std::string_view key) const;
  std::uint64_t UInt(std::string_view key, std::uint64_t max) const;
  bool Bool(std::string_view key) const;
  std::string String(std::string_view key) const;
  Fields Object(std::string_view key) const;
  // An array of exactly `count` items (any count when `count` is npos).
  const Json& Array(std::string_view key, std::size_t count = std::string::npos) const;
  template <std::size_t N>
  std::array<double, N> Numbers(std::string_view key) const {
    const Json& a = Array(key, N);
    std::array<double, N> v{};
    for (std::size_t i = 0; i < N; ++i) v[i] = NumberAt(a[i], Item(key, i));
    return v;
  }

  // The path of `key` (for messages of callers that check values themselves).
  std::string PathOf(std::string_view key) const;
  std::string Item(std::string_view key, std::size_t i) const;
  [[noreturn]] void Fail(const std::string& path, const Json& value, std::string_view expected) const;
  double NumberAt(const Json& value, const std::string& path) const;
  std::int64_t Int64At(const Json& value, const std::string& path) const;
  const std::string& message() const { return message_; }

 private:
  const Json& object_;
  std::string message_;
  std::string path_;
};

}  // namespace waco::foxglove
