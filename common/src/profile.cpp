#include "waco/common/profile.hpp"

#include <pthread.h>
#include <time.h>
#if defined(__x86_64__)
#include <x86intrin.h>
#endif

#include <algorithm>
#include <array>
#include <deque>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace waco::common::profile {

namespace {

constexpr std::int64_t kAlwaysSampledPasses = 16;        // a section's first passes are CPU-sampled
constexpr std::int64_t kTickCalibrationNs = 2000000;     // 2 ms of busy waiting per Reset

// One thread's counters, written by that thread only (relaxed load + store,
// no read-modify-write), read by Take from another.
struct Counters {
  std::atomic<std::int64_t> calls{0}, wall_ticks{0}, self_ticks{0}, cpu_ns{0}, cpu_wall_ticks{0}, cpu_samples{0};
};

inline void Add(std::atomic<std::int64_t>& c, std::int64_t v) {
  c.store(c.load(std::memory_order_relaxed) + v, std::memory_order_relaxed);
}

struct ThreadRecord {
  std::string name;
  bool alive = false;
  bool stale = false;            // ended before the last Reset: not reported
  clockid_t clock{};
  std::int64_t base_cpu_ns = 0;  // the thread's CPU time at the last Reset (0 if started after)
  std::int64_t final_cpu_ns = 0; // at its end
  std::array<Counters, kMaxSections> counters;
};

}  // namespace

struct Registry {
  std::mutex mutex;
  std::array<const char*, kMaxSections> names{};
  std::atomic<int> sections{0};
  std::array<std::unique_ptr<ThreadRecord>, kMaxThreads> threads;
  int thread_count = 0;
  std::atomic<std::uint64_t> dropped{0};   // scopes on threads past kMaxThreads
  Params params;
  std::atomic<bool> enabled{true};
  std::atomic<int> sample_every{16};
  double wall_read_ns = 0.0, cpu_read_ns = 0.0, scope_ns = 0.0;
  std::atomic<std::int64_t> cpu_read_correction_ns{0};   // read by every sampled Scope
  double ns_per_tick = 1.0;                               // measured at Reset

  static Registry& Get() {
    static Registry* r = new Registry;   // never destroyed: threads may outlive main's statics
    return *r;
  }
};

namespace {

std::int64_t Now(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

// The scopes' wall clock, in ticks: the time-stamp counter on x86-64 (10 ns a
// read here against 26 ns for CLOCK_MONOTONIC; constant and invariant on these
// machines, constant_tsc and nonstop_tsc), calibrated against CLOCK_MONOTONIC at
// each Reset; elsewhere CLOCK_MONOTONIC itself (1 tick = 1 ns).
inline std::int64_t Ticks() {
#if defined(__x86_64__)
  return static_cast<std::int64_t>(__rdtsc());
#else
  return Now(CLOCK_MONOTONIC);
#endif
}

// Nanoseconds per tick, over `span_ns` of busy waiting.
double CalibrateTicks(std::int64_t span_ns) {
  const std::int64_t ns0 = Now(CLOCK_MONOTONIC), ticks0 = Ticks();
  std::int64_t ns1 = ns0;
  while (ns1 - ns0 < span_ns) ns1 = Now(CLOCK_MONOTONIC);
  const std::int64_t ticks = Ticks() - ticks0;
  return ticks > 0 ? static_cast<double>(ns1 - ns0) / static_cast<double>(ticks) : 1.0;
}

// Marks the thread's record ended when the thread exits.
struct ThreadSlot {
  ThreadRecord* record = nullptr;
  Scope* top = nullptr;
  ~ThreadSlot() {
    if (!record) return;
    Registry& r = Registry::Get();
    std::lock_guard<std::mutex> lock(r.mutex);
    record->final_cpu_ns = Now(CLOCK_THREAD_CPUTIME_ID);
    record->alive = false;
  }
};
thread_local ThreadSlot tls_slot;

// A record for the calling thread under `name`: a free one of that name (its
// thread ended) is taken over, so that per-run threads do not pile up.
ThreadRecord* Attach(const std::string& name) {
  Registry& r = Registry::Get();
  std::lock_guard<std::mutex> lock(r.mutex);
  ThreadRecord* rec = nullptr;
  for (int i = 0; i < r.thread_count && !rec; ++i)
    if (!r.threads[i]->alive && r.threads[i]->name == name) rec = r.threads[i].get();
  if (!rec) {
    if (r.thread_count == kMaxThreads) return nullptr;
    r.threads[r.thread_count] = std::make_unique<ThreadRecord>();
    rec = r.threads[r.thread_count++].get();
    rec->name = name;
  } else if (rec->stale) {
    for (Counters& c : rec->counters)
      for (auto* f : {&c.calls, &c.wall_ticks, &c.self_ticks, &c.cpu_ns, &c.cpu_wall_ticks, &c.cpu_samples}) f->store(0);
    rec->base_cpu_ns = 0;
  } else {
    rec->base_cpu_ns -= rec->final_cpu_ns;   // the ended thread's CPU since Reset is kept
  }
  rec->stale = false;
  rec->alive = true;
  pthread_getcpuclockid(pthread_self(), &rec->clock);
  return rec;
}

ThreadRecord* ThisThread() {
  if (!tls_slot.record) {
    tls_slot.record = Attach("other");
    if (!tls_slot.record) Registry::Get().dropped.fetch_add(1, std::memory_order_relaxed);
  }
  return tls_slot.record;
}

// SplitMix64's finalizer: a well-mixed hash of a pass number.
std::uint64_t SampleHash(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

volatile std::int64_t g_tick_sink = 0;   // keeps the timed reads

// Mean cost of one read of the tick counter (ns).
double TickReadCostNs() {
  constexpr int kReads = 1000;
  const std::int64_t t0 = Now(CLOCK_MONOTONIC);
  for (int i = 0; i < kReads; ++i) g_tick_sink = Ticks();
  return static_cast<double>(Now(CLOCK_MONOTONIC) - t0) / kReads;
}

// Mean cost of one read of `clock` (ns), over a few hundred reads.
double ReadCostNs(clockid_t clock) {
  constexpr int kReads = 200;
  const std::int64_t t0 = Now(CLOCK_MONOTONIC);
  for (int i = 0; i < kReads; ++i) Now(clock);
  return static_cast<double>(Now(CLOCK_MONOTONIC) - t0) / kReads;
}

// Mean cost of one Scope (ns) on the calling thread, CPU samples included at
// the configured rate: what a section pass costs the run.
double ScopeCostNs() {
  static const Section kCalibration("profile.calibration");
  constexpr int kPasses = 4096;
  const std::int64_t t0 = Now(CLOCK_MONOTONIC);
  for (int i = 0; i < kPasses; ++i) Scope pass(kCalibration);
  return static_cast<double>(Now(CLOCK_MONOTONIC) - t0) / kPasses;
}

}  // namespace

void Params::Validate() const {
  if (cpu_sample_every < 1 || cpu_sample_every > 1000000)
    throw std::invalid_argument("cpu_sample_every = " + std::to_string(cpu_sample_every) + ": must be 1 to 1000000");
}

void Configure(const Params& params) {
  params.Validate();
  Registry& r = Registry::Get();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.params = params;
  r.enabled.store(params.enabled, std::memory_order_relaxed);
  r.sample_every.store(params.cpu_sample_every, std::memory_order_relaxed);
}

const Params& CurrentParams() { return Registry::Get().params; }

Section::Section(const char* name) : name_(name) {
  Registry& r = Registry::Get();
  std::lock_guard<std::mutex> lock(r.mutex);
  const int n = r.sections.load();
  if (n == kMaxSections)
    throw std::length_error(std::string("profile section '") + name + "': more than " +
                            std::to_string(kMaxSections) + " sections");
  r.names[n] = name;
  index_ = n;
  r.sections.store(n + 1);
}

Scope::Scope(const Section& section) : index_(section.index_) {
  Registry& r = Registry::Get();
  if (!r.enabled.load(std::memory_order_relaxed) || !ThisThread()) {
    index_ = -1;
    return;
  }
  Counters& c = tls_slot.record->counters[index_];
  const std::int64_t n = c.calls.load(std::memory_order_relaxed);
  c.calls.store(n + 1, std::memory_order_relaxed);
  // Which passes are sampled is hashed from the pass's number: every Nth pass
  // would alias with periodic work (an estimator tick of 10 with a sweep).
  // The first passes are always sampled, so that a rare section has a CPU time.
  if (n < kAlwaysSampledPasses ||
      SampleHash(static_cast<std::uint64_t>(n)) % static_cast<std::uint64_t>(r.sample_every.load(std::memory_order_relaxed)) == 0)
    cpu0_ns_ = Now(CLOCK_THREAD_CPUTIME_ID);
  parent_ = tls_slot.top;
  tls_slot.top = this;
  t0_ticks_ = Ticks();
}

Scope::~Scope() {
  if (index_ < 0) return;
  const std::int64_t wall = Ticks() - t0_ticks_;   // ticks, until Take
  Counters& c = tls_slot.record->counters[index_];
  Add(c.wall_ticks, wall);
  Add(c.self_ticks, wall - child_ticks_);
  if (cpu0_ns_ >= 0) {
    // Less one clock read: the sampled interval holds about one read's cost that the wall interval does not.
    const std::int64_t read_ns = Registry::Get().cpu_read_correction_ns.load(std::memory_order_relaxed);
    Add(c.cpu_ns, std::max<std::int64_t>(0, Now(CLOCK_THREAD_CPUTIME_ID) - cpu0_ns_ - read_ns));   // ns
    Add(c.cpu_wall_ticks, wall);
    Add(c.cpu_samples, 1);
  }
  tls_slot.top = parent_;
  if (parent_) parent_->child_ticks_ += wall;
}

const Section& Named(const std::string& name) {
  static std::mutex mutex;
  static std::deque<std::string> names;          // stable addresses for the sections' names
  static std::deque<std::unique_ptr<Section>> sections;
  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return *sections[i];
  names.push_back(name);
  sections.push_back(std::make_unique<Section>(names.back().c_str()));
  return *sections.back();
}

void NameThisThread(const std::string& name) {
  if (tls_slot.record) {
    Registry& r = Registry::Get();
    std::lock_guard<std::mutex> lock(r.mutex);
    tls_slot.record->name = name;
    return;
  }
  tls_slot.record = Attach(name);
}

void Reset() {
  Registry& r = Registry::Get();
  const double wall_ns = TickReadCostNs(), cpu_ns = ReadCostNs(CLOCK_THREAD_CPUTIME_ID);
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    r.cpu_read_ns = cpu_ns;
    r.cpu_read_correction_ns.store(static_cast<std::int64_t>(cpu_ns));   // before the calibration: it is corrected too
  }
  const double ns_per_tick = CalibrateTicks(kTickCalibrationNs);
  const double scope_ns = r.enabled.load() ? ScopeCostNs() : 0.0;
  std::lock_guard<std::mutex> lock(r.mutex);
  r.ns_per_tick = ns_per_tick;
  r.wall_read_ns = wall_ns;
  r.scope_ns = scope_ns;
  r.dropped.store(0);
  for (int i = 0; i < r.thread_count; ++i) {
    ThreadRecord& t = *r.threads[i];
    for (Counters& c : t.counters)
      for (auto* f : {&c.calls, &c.wall_ticks, &c.self_ticks, &c.cpu_ns, &c.cpu_wall_ticks, &c.cpu_samples})
        f->store(0, std::memory_order_relaxed);
    t.stale = !t.alive;
    t.base_cpu_ns = t.alive ? Now(t.clock) : 0;
  }
}

Snapshot Take() {
  Registry& r = Registry::Get();
  std::lock_guard<std::mutex> lock(r.mutex);
  Snapshot s;
  s.wall_clock_read_ns = r.wall_read_ns;
  s.cpu_clock_read_ns = r.cpu_read_ns;
  s.scope_ns = r.scope_ns;
  const int n_sections = r.sections.load();
  const double ms_per_tick = 1e-6 * r.ns_per_tick;
  // Per section, per thread name (threads of one name are summed).
  std::vector<std::vector<SectionFigures>> sections(static_cast<std::size_t>(n_sections));
  std::vector<std::vector<double>> cpu_wall_ms(sections.size());
  for (int i = 0; i < r.thread_count; ++i) {
    const ThreadRecord& t = *r.threads[i];
    if (t.stale) continue;
    ThreadFigures tf{t.name, 1e-6 * static_cast<double>((t.alive ? Now(t.clock) : t.final_cpu_ns) - t.base_cpu_ns),
                     0.0};
    for (int k = 0; k < n_sections; ++k) {
      const Counters& c = t.counters[k];
      const std::int64_t calls = c.calls.load(std::memory_order_relaxed);
      if (calls == 0) continue;
      auto& per_thread = sections[k];
      auto it = std::find_if(per_thread.begin(), per_thread.end(), [&](const auto& f) { return f.thread == t.name; });
      if (it == per_thread.end()) {
        per_thread.push_back({r.names[k], t.name});
        cpu_wall_ms[k].push_back(0.0);
        it = per_thread.end() - 1;
      }
      SectionFigures& f = *it;
      f.calls += static_cast<std::uint64_t>(calls);
      f.wall_ms += ms_per_tick * c.wall_ticks.load(std::memory_order_relaxed);
      f.self_wall_ms += ms_per_tick * c.self_ticks.load(std::memory_order_relaxed);
      f.cpu_ms += 1e-6 * c.cpu_ns.load(std::memory_order_relaxed);
      cpu_wall_ms[k][it - per_thread.begin()] += ms_per_tick * c.cpu_wall_ticks.load(std::memory_order_relaxed);
      f.cpu_samples += static_cast<std::uint64_t>(c.cpu_samples.load(std::memory_order_relaxed));
      tf.in_sections_ms += ms_per_tick * c.self_ticks.load(std::memory_order_relaxed);
      s.scopes += static_cast<std::uint64_t>(calls);
    }
    const auto same = std::find_if(s.threads.begin(), s.threads.end(), [&](const auto& o) { return o.name == t.name; });
    if (same == s.threads.end()) {
      s.threads.push_back(tf);
    } else {
      same->cpu_ms += tf.cpu_ms;
      same->in_sections_ms += tf.in_sections_ms;
    }
  }
  for (int k = 0; k < n_sections; ++k)
    for (std::size_t j = 0; j < sections[k].size(); ++j) {
      SectionFigures& f = sections[k][j];
      s.cpu_samples += f.cpu_samples;
      // The sampled passes' CPU/wall ratio applied to all passes.
      // and never above the wall time (one thread's CPU cannot exceed it; short
      // passes' samples are at the CPU clock's resolution).
      f.cpu_ms = cpu_wall_ms[k][j] > 0.0 ? std::min(f.wall_ms, f.wall_ms * (f.cpu_ms / cpu_wall_ms[k][j])) : 0.0;
      s.sections.push_back(std::move(f));
    }
  return s;
}

double Snapshot::EstimatedOverheadMs() const { return 1e-6 * static_cast<double>(scopes) * scope_ns; }

std::int64_t WallNs() { return Now(CLOCK_MONOTONIC); }
std::int64_t ThreadCpuNs() { return Now(CLOCK_THREAD_CPUTIME_ID); }

}  // namespace waco::common::profile
