#pragma once
// A token bucket (private to waco_rosbridge): one connection's message budget.
// It holds at most `capacity` tokens, starts full and refills at `rate_per_s`;
// each message takes one. Times are seconds on any monotonic clock. Not
// thread-safe (one per connection, on the network thread).

#include <algorithm>

namespace waco::rosbridge {

class TokenBucket {
 public:
  TokenBucket(double rate_per_s, double capacity, double t_s)
      : rate_per_s_(rate_per_s), capacity_(capacity), tokens_(capacity), t_s_(t_s) {}
  // Takes a token at time `t_s` (not before the previous call); false, taking
  // nothing, when the bucket is empty.
  bool Take(double t_s) {
    tokens_ = std::min(capacity_, tokens_ + std::max(0.0, t_s - t_s_) * rate_per_s_);
    t_s_ = std::max(t_s_, t_s);
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }

 private:
  double rate_per_s_, capacity_, tokens_, t_s_;
};

}  // namespace waco::rosbridge
