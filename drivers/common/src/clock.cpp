#include "waco/drivers/clock.hpp"

namespace waco::drivers {

double ClockMapper::ToRobot(double t_device_wrapped_s, double t_arrival_s) {
  const double period = params_.wrap_period_s;
  if (have_last_ && period > 0 && t_device_wrapped_s < last_wrapped_s_ - 0.5 * period) ++wraps_;
  have_last_ = true;
  last_wrapped_s_ = t_device_wrapped_s;
  last_unwrapped_s_ = t_device_wrapped_s + static_cast<double>(wraps_) * period;
  const double offset = t_arrival_s - last_unwrapped_s_;
  // Sliding-window minimum: drop what is older than the window, and every entry
  // at the back that the new one undercuts (it can never be the minimum again).
  while (!window_.empty() && window_.front().t_arrival < t_arrival_s - params_.window_s) window_.pop_front();
  while (!window_.empty() && window_.back().offset >= offset) window_.pop_back();
  window_.push_back({t_arrival_s, offset});
  return last_unwrapped_s_ + window_.front().offset;
}

LinkCountersSnapshot Snapshot(const LinkCounters& c) {
  LinkCountersSnapshot s;
  s.bytes = c.bytes.load();
  s.frames = c.frames.load();
  s.checksum_failures = c.checksum_failures.load();
  s.malformed = c.malformed.load();
  s.dropped = c.dropped.load();
  s.gaps = c.gaps.load();
  s.sent = c.sent.load();
  return s;
}

}  // namespace waco::drivers
