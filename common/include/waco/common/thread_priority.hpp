#pragma once
// The calling thread's scheduling priority, for helper threads that must not
// take a core from the thread that owns simulated time (the recording threads:
// docs/performance.md). Linux threads have a nice value each.

namespace waco::common {

inline constexpr int kNiceMax = 19;   // the lowest priority

// Sets the calling thread's nice value to `nice` (0..kNiceMax; 0 leaves it
// as it is). A thread may lower its priority without privileges; returns false
// (and changes nothing) when the system refuses or `nice` is out of range.
bool LowerThisThreadPriority(int nice);

}  // namespace waco::common
