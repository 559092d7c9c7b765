#pragma once
// The always-on profile (docs/performance.md): wall and CPU time per named
// section of the twin, on the thread that ran it, cheap enough to stay on in
// every run.
//
// A section is a static object (`static profile::Section kIcp("icp.match");`
// at namespace or function scope); a `profile::Scope` on the stack times one
// pass through it. Scopes nest per thread: a section's `self` time is its
// wall time less that of the scopes opened inside it on the same thread, so
// the self times of one thread add up to what that thread spent in sections.
//
// Cost: every scope reads the wall clock twice (the time-stamp counter on
// x86-64, calibrated against CLOCK_MONOTONIC at Reset: about 10 ns). Thread CPU
// time (CLOCK_THREAD_CPUTIME_ID) is a system call, about a microsecond on a VM,
// so it is read on one pass in `cpu_sample_every` of a section only (chosen by a
// hash of the pass's number, which periodic work cannot alias with), less one
// read's measured cost; a section's CPU time is its wall time times the CPU/wall
// ratio of its sampled passes. Threads' own CPU totals are exact.
//
// Threads: Scope and the counters may be used from any thread (relaxed
// atomics). Register a thread's name once with `NameThisThread` (for example
// "lockstep", "worker", "recorder", "mcap_writer"); unnamed threads show as
// "other". Reset / Snapshot belong to the run's owner, between runs or at
// their end; sections stay registered for the process's life.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

namespace waco::common::profile {

inline constexpr int kMaxSections = 128;
inline constexpr int kMaxThreads = 16;

struct Params {
  bool enabled = true;
  int cpu_sample_every = 256;  // read thread CPU time on one pass in N of a section (hashed), and on its first 16
  template <class V>
  void VisitFields(V& v) {
    v("enabled", enabled);
    v("cpu_sample_every", cpu_sample_every);
  }
  void Validate() const;       // throws std::invalid_argument naming the field
};

// Applies to every later Scope in the process (call it before a run starts).
void Configure(const Params& params);
const Params& CurrentParams();

class Section {
 public:
  // `name` must outlive the process (a string literal); dotted, component first
  // ("physics.step", "icp.match"). Throws past kMaxSections.
  explicit Section(const char* name);
  Section(const Section&) = delete;
  Section& operator=(const Section&) = delete;
  const char* name() const { return name_; }

 private:
  friend class Scope;
  friend struct Registry;
  const char* name_;
  int index_;
};

// The section of that name, created on first use (for names made at run time,
// such as an executor's components); the same object for the same name.
const Section& Named(const std::string& name);

// Times one pass through `section`, from construction to destruction.
class Scope {
 public:
  explicit Scope(const Section& section);
  ~Scope();
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;

 private:
  int index_;
  std::int64_t t0_ticks_ = 0;     // the wall clock's ticks (profile.cpp: the TSC on x86-64)
  std::int64_t cpu0_ns_ = -1;     // -1: this pass is not CPU-sampled
  std::int64_t child_ticks_ = 0;
  Scope* parent_ = nullptr;
};

// Names the calling thread in the profile (once per thread; a thread may be renamed).
void NameThisThread(const std::string& name);

// One section on one named thread (a section run on two threads gives two).
struct SectionFigures {
  std::string name;
  std::string thread;
  std::uint64_t calls = 0;
  double wall_ms = 0.0;               // inclusive
  double self_wall_ms = 0.0;          // less nested scopes on the same thread
  double cpu_ms = 0.0;                // wall_ms x the sampled passes' CPU/wall ratio
  std::uint64_t cpu_samples = 0;
};

struct ThreadFigures {
  std::string name;
  double cpu_ms = 0.0;        // exact, CLOCK_THREAD_CPUTIME_ID since the last Reset
  double in_sections_ms = 0;  // wall time in the thread's outermost scopes
};

struct Snapshot {
  std::vector<SectionFigures> sections;   // those with calls > 0, by registration order, then thread
  std::vector<ThreadFigures> threads;
  std::uint64_t scopes = 0, cpu_samples = 0;
  // Measured at Reset: one read of each clock (wall: the scopes' tick
  // counter), and one Scope pass (its two wall-clock reads, its share of CPU
  // samples, the counters), in ns.
  double wall_clock_read_ns = 0.0, cpu_clock_read_ns = 0.0, scope_ns = 0.0;
  // The profile's own cost: scopes x scope_ns (ms).
  double EstimatedOverheadMs() const;
};

// Zeroes every counter and measures the two clocks' cost; threads keep their names.
void Reset();
Snapshot Take();

// Monotonic wall time (ns) and this thread's CPU time (ns): the clocks the profile reads.
std::int64_t WallNs();
std::int64_t ThreadCpuNs();

}  // namespace waco::common::profile
