#include "waco/common/thread_priority.hpp"

#include <sys/resource.h>
#include <unistd.h>

namespace waco::common {

bool LowerThisThreadPriority(int nice) {
  if (nice < 0 || nice > kNiceMax) return false;
  if (nice == 0) return true;
  return setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), nice) == 0;
}

}  // namespace waco::common
