#include "waco/drivers/health_text.hpp"

#include <algorithm>
#include <cstdio>

namespace waco::drivers {

std::string FormatSeconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f s", s);
  return buf;
}

std::optional<std::string> StaleDetail(const std::string& what, double now_s, double start_s, double last_s,
                                       double stale_after_s) {
  const double since_s = std::max(start_s, last_s);
  if (!(now_s - since_s > stale_after_s)) return std::nullopt;
  return what + (last_s < 0 ? " since start " : " for ") + FormatSeconds(now_s - since_s) + " (stale after " +
         FormatSeconds(stale_after_s) + ")";
}

}  // namespace waco::drivers
