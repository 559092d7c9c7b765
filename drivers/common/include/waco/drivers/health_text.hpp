#pragma once
// Texts the drivers put in hal::DeviceStatus::detail and in their errors.
//
// FormatSeconds(s): a duration with three decimals and its unit, "0.250 s".
//
// StaleDetail: the staleness rule of a driver that expects `what` (e.g. "no
// encoder answer") continually. All times are robot-clock seconds; `last_s` < 0
// means nothing came since Start (at `start_s`). std::nullopt while the newer of
// `start_s` and `last_s` is at most `stale_after_s` before `now_s`; otherwise
// "<what> since start 0.123 s (stale after 0.100 s)" (nothing came yet) or
// "<what> for 0.123 s (stale after 0.100 s)".
//
// Pure functions; any thread.

#include <optional>
#include <string>

namespace waco::drivers {

std::string FormatSeconds(double s);

std::optional<std::string> StaleDetail(const std::string& what, double now_s, double start_s, double last_s,
                                       double stale_after_s);

}  // namespace waco::drivers
