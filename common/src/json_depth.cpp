#include "waco/common/json_depth.hpp"

namespace waco::common {

std::optional<JsonNestingExcess> FindJsonNestingBeyond(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0, line = 1;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return JsonNestingExcess{line, i};
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return std::nullopt;
}

}  // namespace waco::common
