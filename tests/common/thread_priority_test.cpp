// A helper thread lowers its own priority (the recording threads), never
// anyone else's; out-of-range values change nothing.

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <thread>

#include "waco/common/thread_priority.hpp"

namespace waco::common {
namespace {

int ThisThreadNice() { return getpriority(PRIO_PROCESS, static_cast<id_t>(gettid())); }

TEST(ThreadPriority, AThreadLowersItsOwnPriorityOnly) {
  const int main_before = ThisThreadNice();
  int in_thread = -100, refused_keeps = -100;
  bool ok = false, refused = true, zero = false;
  std::thread t([&] {
    const int before = ThisThreadNice();
    refused = LowerThisThreadPriority(kNiceMax + 1) || LowerThisThreadPriority(-1);
    refused_keeps = ThisThreadNice() - before;
    zero = LowerThisThreadPriority(0);
    ok = LowerThisThreadPriority(std::min(kNiceMax, before + 5));
    in_thread = ThisThreadNice();
  });
  t.join();
  EXPECT_FALSE(refused);
  EXPECT_EQ(refused_keeps, 0);
  EXPECT_TRUE(zero);
  EXPECT_TRUE(ok);
  EXPECT_EQ(in_thread, std::min(kNiceMax, main_before + 5));
  EXPECT_EQ(ThisThreadNice(), main_before) << "the calling thread's priority only";
}

}  // namespace
}  // namespace waco::common
