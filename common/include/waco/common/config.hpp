#pragma once
// YAML configuration loading with errors that name the file, the field and the value.
//
// A Params struct lists its fields once, in a member template:
//
//   struct Params {
//     double rate_hz = 10.0;          // VLP-16 default (datasheet)
//     double max_incidence_rad = 1.4;
//     template <class V> void VisitFields(V& v) {
//       v("rate_hz", rate_hz);
//       v("max_incidence_rad", max_incidence_rad);
//     }
//     void Validate() const;          // throws std::invalid_argument naming the field
//   };
//
// LoadParams(node, params) walks that list: absent keys keep their defaults,
// unknown keys are errors, a field named `*_rad` may be given in YAML as `*_deg`
// (converted), and nested structs with VisitFields recurse. Every error is a
// ConfigError whose message starts with "<file>:<line>: <dotted.field>".
//
// Enum fields: declare, beside the enum and in its namespace (found by ADL),
//
//   enum class ArmMode { kTorque, kPosition };
//   constexpr std::array<std::pair<ArmMode, const char*>, 2> EnumValues(ArmMode) {
//     return {{{ArmMode::kTorque, "torque"}, {ArmMode::kPosition, "position"}}};
//   }
//
// and the field reads its YAML spelling once; any other value is a ConfigError
// "'x' is not one of: torque, position". EnumName / EnumFromName / ParseEnum
// serve other boundaries (JSON, command lines) with the same spellings.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace waco::common {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The deepest nesting a configuration file may have: open indentation levels,
// "- " / "? " items on one line and open [ { brackets, counted on the text before
// yaml-cpp parses it (its parser recurses per level). Shipped files use < 10.
inline constexpr int kMaxYamlNesting = 64;

// Loads a YAML file; throws ConfigError naming the file (and line) when it is not
// a regular file of at most kMaxConfigFileBytes (common/io.hpp), nests deeper than
// kMaxYamlNesting, has a syntax error or a second document, or repeats a key (or has a list or mapping as key).
YAML::Node LoadYamlFile(const std::string& path);

// Where a node came from, for error messages.
struct ConfigContext {
  std::string file;    // source file ("" for in-memory)
  std::string field;   // dotted path of the node, "" for the root
  std::string Describe(const YAML::Node& node) const;
  ConfigContext Child(const std::string& key) const;
  ConfigContext Index(std::size_t i) const;
};

[[noreturn]] void ThrowConfigError(const ConfigContext& ctx, const YAML::Node& node,
                                   const std::string& message);

template <class T, class = void>
struct HasVisitFields : std::false_type {};
template <class T, class = void>
struct HasValidate : std::false_type {};
template <class T>
struct HasValidate<T, std::void_t<decltype(std::declval<const T&>().Validate())>> : std::true_type {};
template <class T>
struct IsStringMap : std::false_type {};
template <class U>
struct IsStringMap<std::map<std::string, U>> : std::true_type {};
template <class T>
struct IsStdArray : std::false_type {};
template <class U, std::size_t N>
struct IsStdArray<std::array<U, N>> : std::true_type {};
template <class T>
struct IsOptional : std::false_type {};
template <class U>
struct IsOptional<std::optional<U>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class U>
struct IsVector<std::vector<U>> : std::true_type {};
struct FieldProbe {
  template <class U> void operator()(const char*, U&) {}
};
template <class T>
struct HasVisitFields<T, std::void_t<decltype(std::declval<T&>().VisitFields(std::declval<FieldProbe&>()))>>
    : std::true_type {};

// The YAML spelling of an enum value ("<invalid>" for a value outside the list).
template <class E>
const char* EnumName(E value) {
  for (const auto& [v, name] : EnumValues(E{}))
    if (v == value) return name;
  return "<invalid>";
}
// The value spelled `name`, or nullopt.
template <class E>
std::optional<E> EnumFromName(const std::string& name) {
  for (const auto& [v, n] : EnumValues(E{}))
    if (name == n) return v;
  return std::nullopt;
}
// "a, b, c": the allowed spellings, for error messages.
template <class E>
std::string EnumChoices() {
  std::string out;
  for (const auto& [v, n] : EnumValues(E{})) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}
// The value spelled `name`; throws std::invalid_argument
// "<what> '<name>' is not one of: a, b, c" for any other spelling.
template <class E>
E ParseEnum(const std::string& name, const std::string& what) {
  if (const std::optional<E> v = EnumFromName<E>(name)) return *v;
  throw std::invalid_argument(what + " '" + name + "' is not one of: " + EnumChoices<E>());
}

// Converts one scalar/sequence node into a value; throws ConfigError on mismatch.
template <class T>
void ReadValue(const YAML::Node& node, const ConfigContext& ctx, T& out);

namespace detail {
inline std::string NodeText(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "<null>";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  YAML::Emitter e;
  e << YAML::Flow << node;
  return e.c_str();
}
template <class T>
T ReadScalar(const YAML::Node& node, const ConfigContext& ctx, const char* type_name) {
  if (!node.IsScalar()) ThrowConfigError(ctx, node, std::string("expected a ") + type_name + ", got " + NodeText(node));
  T value{};
  if (!YAML::convert<T>::decode(node, value))
    ThrowConfigError(ctx, node, std::string("expected a ") + type_name + ", got " + NodeText(node));
  return value;
}
}  // namespace detail

class FieldReader {
 public:
  FieldReader(const YAML::Node& node, ConfigContext ctx) : node_(node), ctx_(std::move(ctx)) {
    if (node_.IsDefined() && !node_.IsNull() && !node_.IsMap())
      ThrowConfigError(ctx_, node_, "expected a mapping, got " + detail::NodeText(node_));
  }
  template <class T>
  void operator()(const char* key, T& field) {
    std::string k(key);
    known_.insert(k);
    YAML::Node n = Lookup(k);
    YAML::Node d(YAML::NodeType::Undefined);
    std::string deg;
    // `*_rad` fields may be written in degrees as `*_deg`.
    if (EndsWith(k, "_rad")) {
      deg = k.substr(0, k.size() - 4) + "_deg";
      known_.insert(deg);
      d = Lookup(deg);
    }
    const bool has_rad = n.IsDefined() && !n.IsNull();
    const bool has_deg = d.IsDefined() && !d.IsNull();
    if (has_rad && has_deg) ThrowConfigError(ctx_.Child(deg), d, "give either '" + k + "' or '" + deg + "', not both");
    if (has_rad) {
      ReadValue(n, ctx_.Child(k), field);
    } else if (has_deg) {
      ReadValue(d, ctx_.Child(deg), field);
      ScaleDegrees(field);
    }
  }
  // Declares a key that the caller reads by hand.
  void Known(const std::string& key) { known_.insert(key); }
  void RejectUnknownKeys() const {
    if (!node_.IsMap()) return;
    for (const auto& kv : node_) {
      std::string k = kv.first.as<std::string>();
      if (!known_.count(k)) {
        std::ostringstream msg;
        msg << "unknown key '" << k << "'; known keys:";
        for (const auto& kk : known_) msg << " " << kk;
        ThrowConfigError(ctx_.Child(k), kv.first, msg.str());
      }
    }
  }

 private:
  static bool EndsWith(const std::string& s, const std::string& suf) {
    return s.size() >= suf.size() && s.compare(s.size() - suf.size(), suf.size(), suf) == 0;
  }
  YAML::Node Lookup(const std::string& k) const {
    if (!node_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    for (const auto& kv : node_)
      if (kv.first.as<std::string>() == k) return kv.second;
    return YAML::Node(YAML::NodeType::Undefined);
  }
  template <class T>
  static void ScaleDegrees(T& v) {
    constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
    if constexpr (std::is_floating_point_v<T>) {
      v *= kDegToRad;
    } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      v *= kDegToRad;
    } else if constexpr (IsVector<T>::value || IsStdArray<T>::value) {
      if constexpr (std::is_floating_point_v<typename T::value_type>)
        for (auto& x : v) x *= kDegToRad;
    }
  }
  YAML::Node node_;
  ConfigContext ctx_;
  std::set<std::string> known_;
};

// Fills `params` from `node` through Params::VisitFields; unknown keys rejected;
// then calls params.Validate() (when it has one), reporting failures at `node`.
// Nested structs are validated the same way, each at its own location.
template <class P>
void LoadParams(const YAML::Node& node, const ConfigContext& ctx, P& params);

// Calls params.Validate() and rethrows std::invalid_argument as a ConfigError
// located at `node`.
template <class P>
void ValidateAt(const P& params, const YAML::Node& node, const ConfigContext& ctx) {
  try {
    params.Validate();
  } catch (const std::invalid_argument& e) {
    ThrowConfigError(ctx, node, e.what());
  }
}

template <class P>
void LoadParams(const YAML::Node& node, const ConfigContext& ctx, P& params) {
  FieldReader reader(node, ctx);
  params.VisitFields(reader);
  reader.RejectUnknownKeys();
  if constexpr (HasValidate<P>::value) ValidateAt(params, node, ctx);
}

template <class T>
void ReadValue(const YAML::Node& node, const ConfigContext& ctx, T& out) {
  if constexpr (HasVisitFields<T>::value) {
    LoadParams(node, ctx, out);
  } else if constexpr (IsOptional<T>::value) {
    // An optional field: absent (or null) leaves it empty; a given value is read
    // as its type (required fields without a default: Validate checks has_value).
    typename T::value_type v{};
    ReadValue(node, ctx, v);
    out = v;
  } else if constexpr (std::is_same_v<T, bool>) {
    out = detail::ReadScalar<bool>(node, ctx, "boolean");
  } else if constexpr (std::is_integral_v<T>) {
    out = detail::ReadScalar<T>(node, ctx, "integer");
  } else if constexpr (std::is_floating_point_v<T>) {
    out = detail::ReadScalar<T>(node, ctx, "number");
    if (!std::isfinite(out)) ThrowConfigError(ctx, node, "must be finite, got " + detail::NodeText(node));
  } else if constexpr (std::is_same_v<T, std::string>) {
    out = detail::ReadScalar<std::string>(node, ctx, "string");
  } else if constexpr (std::is_enum_v<T>) {
    const std::string name = detail::ReadScalar<std::string>(node, ctx, "string");
    const std::optional<T> value = EnumFromName<T>(name);
    if (!value) ThrowConfigError(ctx, node, "'" + name + "' is not one of: " + EnumChoices<T>());
    out = *value;
  } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    static_assert(T::ColsAtCompileTime == 1, "only vectors");
    if (!node.IsSequence()) ThrowConfigError(ctx, node, "expected a list of numbers, got " + detail::NodeText(node));
    if (T::RowsAtCompileTime != Eigen::Dynamic && node.size() != static_cast<std::size_t>(T::RowsAtCompileTime)) {
      std::ostringstream m;
      m << "expected " << T::RowsAtCompileTime << " numbers, got " << node.size() << ": " << detail::NodeText(node);
      ThrowConfigError(ctx, node, m.str());
    }
    out.resize(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) ReadValue(node[i], ctx.Index(i), out[i]);
  } else if constexpr (IsStringMap<T>::value) {
    if (!node.IsMap()) ThrowConfigError(ctx, node, "expected a mapping, got " + detail::NodeText(node));
    out.clear();
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      ReadValue(kv.second, ctx.Child(key), out[key]);
    }
  } else if constexpr (IsVector<T>::value) {
    if (!node.IsSequence()) ThrowConfigError(ctx, node, "expected a list, got " + detail::NodeText(node));
    out.clear();
    out.resize(node.size());
    for (std::size_t i = 0; i < node.size(); ++i) ReadValue(node[i], ctx.Index(i), out[i]);
  } else {
    // std::array<U, N>
    if (!node.IsSequence() || node.size() != std::tuple_size<T>::value) {
      std::ostringstream m;
      m << "expected a list of " << std::tuple_size<T>::value << " values, got " << detail::NodeText(node);
      ThrowConfigError(ctx, node, m.str());
    }
    for (std::size_t i = 0; i < node.size(); ++i) ReadValue(node[i], ctx.Index(i), out[i]);
  }
}

// Emits the current field values as YAML (the effective configuration, for logs).
class FieldWriter {
 public:
  explicit FieldWriter(YAML::Node& out) : out_(out) {}
  template <class T>
  void operator()(const char* key, const T& field) {
    if constexpr (HasVisitFields<T>::value) {
      YAML::Node child;
      FieldWriter w(child);
      const_cast<T&>(field).VisitFields(w);
      out_[key] = child;
    } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
      std::vector<double> v(field.data(), field.data() + field.size());
      out_[key] = v;
    } else if constexpr (IsVector<T>::value || IsStdArray<T>::value) {
      if constexpr (HasVisitFields<typename T::value_type>::value) {
        YAML::Node seq(YAML::NodeType::Sequence);
        for (const auto& e : field) {
          YAML::Node child;
          FieldWriter w(child);
          const_cast<typename T::value_type&>(e).VisitFields(w);
          seq.push_back(child);
        }
        out_[key] = seq;
      } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<typename T::value_type>, typename T::value_type>) {
        YAML::Node seq(YAML::NodeType::Sequence);
        for (const auto& e : field) seq.push_back(std::vector<double>(e.data(), e.data() + e.size()));
        out_[key] = seq;
      } else {
        out_[key] = std::vector<typename T::value_type>(field.begin(), field.end());
      }
    } else if constexpr (std::is_enum_v<T>) {
      out_[key] = EnumName(field);
    } else if constexpr (IsOptional<T>::value) {
      if (field) (*this)(key, *field);
    } else {
      out_[key] = field;
    }
  }

 private:
  YAML::Node& out_;
};

template <class P>
YAML::Node ParamsToYaml(const P& params) {
  YAML::Node n(YAML::NodeType::Map);
  FieldWriter w(n);
  const_cast<P&>(params).VisitFields(w);
  return n;
}

// Helpers for Validate() implementations.
// A number for a message: 6 significant digits ("1e+308", "0.002", "-5").
std::string NumberText(double value);
void RequirePositive(double value, const char* field);
void RequireNonNegative(double value, const char* field);
void RequireInRange(double value, double lo, double hi, const char* field);

// A configuration file holding one section under a single top-level key (for
// example `mpc:`): the section and its context. Throws ConfigError naming the
// file for any other top-level key or a missing section.
struct YamlSection {
  YAML::Node node;
  ConfigContext ctx;
};
YamlSection LoadYamlSection(const std::string& path, const std::string& key);

}  // namespace waco::common
