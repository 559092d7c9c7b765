// The always-on profile: nested scopes' self time, threads by name, CPU time
// from sampled passes, Reset between runs, and off when disabled.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "waco/common/profile.hpp"

namespace waco::common::profile {
namespace {

const Section kOuter("test.outer");
const Section kInner("test.inner");
const Section kWorker("test.worker");

// Spins (uses CPU) for about `ms` of wall time.
void Spin(double ms) {
  const std::int64_t end = WallNs() + static_cast<std::int64_t>(ms * 1e6);
  while (WallNs() < end) {
  }
}

const SectionFigures* Find(const Snapshot& s, const std::string& name) {
  for (const auto& f : s.sections)
    if (f.name == name) return &f;
  return nullptr;
}

TEST(Profile, NestedScopesGiveSelfTimeAndTheirThread) {
  Configure({true, 1});   // every pass CPU-sampled
  NameThisThread("test_main");
  Reset();
  for (int i = 0; i < 4; ++i) {
    Scope outer(kOuter);
    Spin(1.0);
    Scope inner(kInner);
    Spin(2.0);
  }
  const Snapshot s = Take();
  const SectionFigures* outer = Find(s, "test.outer");
  const SectionFigures* inner = Find(s, "test.inner");
  ASSERT_TRUE(outer && inner);
  EXPECT_EQ(outer->calls, 4u);
  EXPECT_EQ(inner->calls, 4u);
  EXPECT_GE(inner->wall_ms, 8.0);
  EXPECT_GE(outer->wall_ms, outer->self_wall_ms + inner->wall_ms - 1e-9);
  EXPECT_NEAR(outer->self_wall_ms, outer->wall_ms - inner->wall_ms, 1e-6);
  EXPECT_EQ(outer->thread, "test_main");
  // How much of the wall time is CPU depends on the machine's load (a
  // preempted thread uses none).
  EXPECT_EQ(inner->cpu_samples, 4u);
  EXPECT_GT(inner->cpu_ms, 0.0);
  EXPECT_LE(inner->cpu_ms, 1.05 * inner->wall_ms);
  EXPECT_EQ(s.scopes, 8u);
  EXPECT_GT(s.scope_ns, 0.0);
  EXPECT_NEAR(s.EstimatedOverheadMs(), 8 * s.scope_ns * 1e-6, 1e-12);
  EXPECT_EQ(Find(s, "profile.calibration"), nullptr);
  Configure({});
}

// One pass in N is CPU-sampled, chosen by a hash: a section run 6400 times
// gets about 100 samples, and work on every 10th pass is not aliased away.
TEST(Profile, SampledPassesAreSpreadOverPeriodicWork) {
  Configure({true, 64});
  Reset();
  for (int i = 0; i < 6400; ++i) {
    Scope pass(kOuter);
    if (i % 10 == 0) Spin(0.02);
  }
  const SectionFigures* f = Find(Take(), "test.outer");
  ASSERT_TRUE(f);
  EXPECT_GT(f->cpu_samples, 60u);
  EXPECT_LT(f->cpu_samples, 140u);
  Configure({});
}

TEST(Profile, ASleepingPassCostsWallTimeNotCpu) {
  Configure({true, 1});
  Reset();
  {
    Scope pass(kOuter);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const Snapshot s = Take();
  const SectionFigures* f = Find(s, "test.outer");
  ASSERT_TRUE(f);
  EXPECT_GE(f->wall_ms, 20.0);
  EXPECT_LT(f->cpu_ms, 5.0);   // accounting, not speed: a sleep is wall time without CPU
  Configure({});
}

TEST(Profile, ThreadsAreReportedByNameAndTheirCpuIsKeptAfterTheyEnd) {
  Configure({true, 1});   // every pass sampled: the section's CPU is the thread's
  Reset();
  std::thread t([] {
    NameThisThread("test_worker");
    Scope pass(kWorker);
    Spin(15.0);
  });
  t.join();
  const Snapshot s = Take();
  const SectionFigures* f = Find(s, "test.worker");
  ASSERT_TRUE(f);
  EXPECT_EQ(f->thread, "test_worker");
  bool found = false;
  for (const auto& th : s.threads)
    if (th.name == "test_worker") {
      found = true;
      EXPECT_GT(th.cpu_ms, 0.0);
      EXPECT_NEAR(th.cpu_ms, f->cpu_ms, 1.0);
      EXPECT_GE(th.in_sections_ms, 15.0);
    }
  EXPECT_TRUE(found);
  // The next run does not see it.
  Reset();
  for (const auto& th : Take().threads) EXPECT_NE(th.name, "test_worker");
  Configure({});
}

TEST(Profile, ResetZeroesAndDisabledRecordsNothing) {
  Configure({});
  { Scope pass(kOuter); }
  Reset();
  EXPECT_EQ(Find(Take(), "test.outer"), nullptr);
  Configure({false, 16});
  Reset();
  { Scope pass(kOuter); }
  EXPECT_EQ(Take().scopes, 0u);
  Configure({});
}

TEST(Profile, ParamsAreValidated) {
  EXPECT_THROW(Configure({true, 0}), std::invalid_argument);
  try {
    Params{true, -3}.Validate();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cpu_sample_every = -3"), std::string::npos);
  }
}

}  // namespace
}  // namespace waco::common::profile
