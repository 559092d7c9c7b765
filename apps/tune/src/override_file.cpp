#include "waco/tune/override_file.hpp"

#include <sstream>

#include "waco/common/config.hpp"
#include "waco/common/io.hpp"
#include "waco/tune/space.hpp"

namespace waco::tune {

std::vector<std::string> ReadOverrideFile(const std::string& path) {
  const YAML::Node root = common::LoadYamlFile(path);
  const common::ConfigContext ctx{path, ""};
  if (root.IsNull()) return {};
  if (!root.IsMap())
    common::ThrowConfigError(ctx, root, "an override file is a mapping of dotted.key: value (docs/tuning.md)");
  std::vector<std::string> out;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key.empty() || key.find('=') != std::string::npos)
      common::ThrowConfigError(ctx.Child(key), kv.first, "not a dotted scenario key");
    if (!kv.second.IsDefined() || kv.second.IsNull() || kv.second.IsMap())
      common::ThrowConfigError(ctx.Child(key), kv.second, "expected a value or a list, got " +
                                                              common::detail::NodeText(kv.second));
    YAML::Emitter e;
    e << YAML::Flow << kv.second;
    out.push_back(key + "=" + e.c_str());
  }
  return out;
}

void WriteOverrideFile(const std::string& path, const std::vector<std::string>& comment,
                       const std::vector<std::pair<std::string, double>>& values) {
  std::ostringstream s;
  for (const auto& line : comment) s << "# " << line << "\n";
  // Keys double-quoted: list indices ("weights[2]") stay plain text for any YAML reader.
  for (const auto& [key, value] : values) s << "\"" << key << "\": " << ValueText(value) << "\n";
  common::WriteFileAtomic(path, s.str());
}

}  // namespace waco::tune
