#include "waco/common/config.hpp"

#include <fstream>

namespace waco::common {

YAML::Node LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string ConfigContext::Describe(const YAML::Node& node) const {
  std::ostringstream s;
  s << (file.empty() ? "<yaml>" : file);
  if (node.IsDefined() && node.Mark().line >= 0) s << ":" << node.Mark().line + 1;
  s << ": " << (field.empty() ? "<root>" : field);
  return s.str();
}

ConfigContext ConfigContext::Child(const std::string& key) const {
  return {file, field.empty() ? key : field + "." + key};
}

ConfigContext ConfigContext::Index(std::size_t i) const {
  return {file, field + "[" + std::to_string(i) + "]"};
}

void ThrowConfigError(const ConfigContext& ctx, const YAML::Node& node, const std::string& message) {
  throw ConfigError(ctx.Describe(node) + ": " + message);
}

void RequirePositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + ": must be positive");
}
void RequireNonNegative(double value, const char* field) {
  if (!(value >= 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + ": must be >= 0");
}
void RequireInRange(double value, double lo, double hi, const char* field) {
  if (!(value >= lo && value <= hi))
    throw std::invalid_argument(std::string(field) + " = " + std::to_string(value) + ": must be in [" +
                                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

YamlSection LoadYamlSection(const std::string& path, const std::string& key) {
  const YAML::Node root = LoadYamlFile(path);
  const ConfigContext ctx{path, ""};
  FieldReader top(root, ctx);
  top.Known(key);
  top.RejectUnknownKeys();
  if (!root[key]) ThrowConfigError(ctx, root, "missing key '" + key + "'");
  return {root[key], ctx.Child(key)};
}

}  // namespace waco::common
