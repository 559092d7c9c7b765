// MtiDriver against a device the test plays on a pseudo-terminal: it waits for
// the contract's command bytes (written out by hand) and answers with
// hand-built messages, then streams MTData2 samples built from the contract's
// layout. Waits have generous deadlines; nothing asserts on timing.
#include "waco/drivers/xsens/mti_driver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "drivers/support/test_helpers.hpp"
#include "waco/common/posix_io.hpp"

namespace waco::drivers::xsens {
namespace {

using Bytes = std::vector<std::uint8_t>;
using hal::DeviceHealth;
using waco::test::WhatThrown;

// --- the device's side, from docs/hil_wire.md --------------------------------------
const Bytes kGoToConfigCmd = {0xFA, 0xFF, 0x30, 0x00, 0xD1};
const Bytes kReqDidCmd = {0xFA, 0xFF, 0x00, 0x00, 0x01};
const Bytes kSetOutputCmd = {0xFA, 0xFF, 0xC0, 0x14,                          //
                             0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF,  // counter, time: every sample
                             0x40, 0x20, 0x00, 0xFA, 0x80, 0x20, 0x00, 0xFA,  // acc, gyr: 250 Hz
                             0xE0, 0x20, 0xFF, 0xFF, 0x9F};                   // status: every sample
const Bytes kReqConfigurationCmd = {0xFA, 0xFF, 0x0C, 0x00, 0xF5};
const Bytes kGoToMeasurementCmd = {0xFA, 0xFF, 0x10, 0x00, 0xF1};

const Bytes kGoToConfigAck = {0xFA, 0xFF, 0x31, 0x00, 0xD0};
const Bytes kDeviceIdAnswer = {0xFA, 0xFF, 0x01, 0x04, 0x03, 0x70, 0x00, 0x01, 0x88};
const Bytes kSetOutputAck = {0xFA, 0xFF, 0xC1, 0x14,                          //
                             0x10, 0x20, 0xFF, 0xFF, 0x10, 0x60, 0xFF, 0xFF,  //
                             0x40, 0x20, 0x00, 0xFA, 0x80, 0x20, 0x00, 0xFA,  //
                             0xE0, 0x20, 0xFF, 0xFF, 0x9E};
const Bytes kGoToMeasurementAck = {0xFA, 0xFF, 0x11, 0x00, 0xF0};
const Bytes kErrorInvalidParameter = {0xFA, 0xFF, 0x42, 0x01, 0x21, 0x9D};

// A message by the contract's rule: FA FF MID LEN DATA CS, sum after FA = 0 mod 256.
Bytes Frame(std::uint8_t mid, const Bytes& data) {
  Bytes m = {0xFA, 0xFF, mid, static_cast<std::uint8_t>(data.size())};
  m.insert(m.end(), data.begin(), data.end());
  unsigned sum = 0;
  for (std::size_t i = 1; i < m.size(); ++i) sum += m[i];
  m.push_back(static_cast<std::uint8_t>(-sum & 0xFF));
  return m;
}
void Be(Bytes& b, std::uint32_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void BeFloat(Bytes& b, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof(bits));
  Be(b, bits, 4);
}

// Configuration (0x0D), legacy layout, 118 bytes: master id 03 70 00 01,
// sampling period 461 (1/115200 s), one device.
Bytes ConfigurationAnswer() {
  Bytes d(118, 0);
  d[0] = 0x03, d[1] = 0x70, d[3] = 0x01;
  d[4] = 0x01, d[5] = 0xCD;
  d[97] = 0x01;
  d[98] = 0x03, d[99] = 0x70, d[101] = 0x01;
  return Frame(0x0D, d);
}

struct Sample {
  std::uint16_t counter = 0;
  std::uint32_t ticks = 0;
  std::array<float, 3> acc{}, gyr{};
  std::uint32_t status = 0x3;
};
// MTData2 with the contract's packets in the contract's order.
Bytes MtData2Frame(const Sample& s) {
  Bytes d;
  d.insert(d.end(), {0x10, 0x20, 0x02});
  Be(d, s.counter, 2);
  d.insert(d.end(), {0x10, 0x60, 0x04});
  Be(d, s.ticks, 4);
  d.insert(d.end(), {0x40, 0x20, 0x0C});
  for (float f : s.acc) BeFloat(d, f);
  d.insert(d.end(), {0x80, 0x20, 0x0C});
  for (float f : s.gyr) BeFloat(d, f);
  d.insert(d.end(), {0xE0, 0x20, 0x04});
  Be(d, s.status, 4);
  return Frame(0x36, d);
}

// The device on the master side of a pseudo-terminal.
class FakeMti {
 public:
  struct Behaviour {
    int unanswered_goto_configs = 0;      // before the first answer; -1: never answers
    bool refuse_output_configuration = false;
  };
  explicit FakeMti(const Behaviour& b) : pty_(common::PseudoTerminal::Open("")), b_(b) {
    thread_ = std::thread([this] { Run(); });
  }
  ~FakeMti() { Close(); }
  const std::string& path() const { return pty_.slave_path(); }
  void Write(const Bytes& b) {
    std::lock_guard<std::mutex> lock(write_mutex_);
    EXPECT_TRUE(pty_.WriteAll(b.data(), b.size()));
  }
  int Count(const Bytes& command) const {
    std::lock_guard<std::mutex> lock(count_mutex_);
    const auto it = counts_.find(command);
    return it == counts_.end() ? 0 : it->second;
  }
  // Closes the master: the driver's line is gone.
  void Close() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
    pty_.Close();
  }

 private:
  void Run() {
    Bytes in;
    std::array<std::uint8_t, 256> buf;
    while (!stop_) {
      const long n = pty_.Read(buf.data(), buf.size(), 0.01);
      if (n < 0) return;
      in.insert(in.end(), buf.begin(), buf.begin() + n);
      while (TakeCommand(in)) {
      }
    }
  }
  // Finds the earliest known command in `in`, answers it, drops it and what preceded it.
  bool TakeCommand(Bytes& in) {
    const Bytes* commands[] = {&kGoToConfigCmd, &kReqDidCmd, &kSetOutputCmd, &kReqConfigurationCmd,
                               &kGoToMeasurementCmd};
    auto first = in.end();
    const Bytes* found = nullptr;
    for (const Bytes* c : commands) {
      const auto at = std::search(in.begin(), in.end(), c->begin(), c->end());
      if (at < first) first = at, found = c;
    }
    if (!found) return false;
    in.erase(in.begin(), first + static_cast<std::ptrdiff_t>(found->size()));
    int count;
    {
      std::lock_guard<std::mutex> lock(count_mutex_);
      count = ++counts_[*found];
    }
    Answer(*found, count);
    return true;
  }
  void Answer(const Bytes& command, int count) {
    if (&command == &kGoToConfigCmd) {
      if (b_.unanswered_goto_configs < 0) return;
      if (count <= b_.unanswered_goto_configs) {
        // Still streaming from an earlier session: a sample and some noise.
        Write(MtData2Frame(Sample{1, 2, {0, 0, 9.81f}, {0, 0, 0}}));
        Write({0x00, 0xFA, 0x42});
        return;
      }
      Write(kGoToConfigAck);
    } else if (&command == &kReqDidCmd) {
      Write(kDeviceIdAnswer);
    } else if (&command == &kSetOutputCmd) {
      Write(b_.refuse_output_configuration ? kErrorInvalidParameter : kSetOutputAck);
    } else if (&command == &kReqConfigurationCmd) {
      Write(ConfigurationAnswer());
    } else if (&command == &kGoToMeasurementCmd) {
      Write(kGoToMeasurementAck);
    }
  }

  common::PseudoTerminal pty_;
  Behaviour b_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::mutex write_mutex_;
  mutable std::mutex count_mutex_;
  std::map<Bytes, int> counts_;
};

// Waits (at most 10 s, a safety net, not an assertion) until `done` holds.
bool WaitFor(const std::function<bool()>& done) { return waco::test::WaitUntil(done, 10.0); }

// Drains until `n` samples have come.
std::vector<hal::ImuSample> DrainN(MtiDriver& driver, std::size_t n) {
  std::vector<hal::ImuSample> samples;
  WaitFor([&] {
    driver.Drain(samples);
    return samples.size() >= n;
  });
  return samples;
}

MtiDriver::Params ParamsFor(const std::string& path) {
  MtiDriver::Params p;
  p.device_path = path;
  p.command_timeout_s = 0.2;   // roomy: the test shares two cores with builds
  p.stale_after_s = 5.0;
  return p;
}

bool Contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(MtiDriver, HandshakeThenStreamIntoDrain) {
  FakeMti device({2, false});   // two GoToConfigs unanswered, while still streaming
  RobotClock clock;
  clock.Start();
  MtiDriver driver(ParamsFor(device.path()), clock);
  driver.Start();
  const double t_started_s = clock.Now();

  EXPECT_GE(device.Count(kGoToConfigCmd), 3);
  EXPECT_GE(device.Count(kReqDidCmd), 1);
  EXPECT_GE(device.Count(kSetOutputCmd), 1);
  EXPECT_GE(device.Count(kReqConfigurationCmd), 1);
  EXPECT_GE(device.Count(kGoToMeasurementCmd), 1);
  EXPECT_EQ(driver.device_id(), 0x03700001u);
  EXPECT_EQ(driver.configuration().number_of_devices, 1);
  EXPECT_EQ(driver.configuration().sampling_period_ticks, 461);
  EXPECT_GE(driver.Counters().dropped, 1u);   // the samples streamed before GoToConfig
  EXPECT_GE(driver.Counters().sent, 7u);
  // No sample yet: ok within stale_after_s of Start, stale after.
  EXPECT_EQ(driver.Health(t_started_s).health, DeviceHealth::kOk);
  const hal::DeviceStatus early = driver.Health(t_started_s + 100.0);
  EXPECT_EQ(early.health, DeviceHealth::kStale);
  EXPECT_TRUE(Contains(early.detail, "no MTData2")) << early.detail;

  // Ten samples at 250 Hz across SampleTimeFine's day wrap, counter 100..110
  // without 105, garbage first, the first sample in two writes.
  std::vector<Sample> sent;
  for (int k = 0; k <= 10; ++k) {
    if (k == 5) continue;
    Sample s;
    s.counter = static_cast<std::uint16_t>(100 + k);
    s.ticks = (kSampleTimeFineWrapTicks - 120 + 40u * k) % kSampleTimeFineWrapTicks;
    s.acc = {0.1f * k, -0.2f, 9.81f};
    s.gyr = {0.01f * k, 0.f, -0.5f};
    sent.push_back(s);
  }
  device.Write({0x00, 0xFA, 0x13, 0x55});
  const Bytes first = MtData2Frame(sent[0]);
  device.Write(Bytes(first.begin(), first.begin() + 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));   // likely two reads
  device.Write(Bytes(first.begin() + 20, first.end()));
  Bytes rest;
  for (std::size_t i = 1; i < sent.size(); ++i) {
    const Bytes f = MtData2Frame(sent[i]);
    rest.insert(rest.end(), f.begin(), f.end());
  }
  device.Write(rest);

  const std::vector<hal::ImuSample> samples = DrainN(driver, sent.size());
  ASSERT_EQ(samples.size(), sent.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(samples[i].specific_force_mps2[a], static_cast<double>(sent[i].acc[a])) << i;
      EXPECT_EQ(samples[i].angular_velocity_radps[a], static_cast<double>(sent[i].gyr[a])) << i;
    }
    EXPECT_GE(samples[i].t_arrival_s, t_started_s);
    EXPECT_LE(samples[i].t_s, samples[i].t_arrival_s + 1e-9) << i;   // the offset is a minimum delay
    if (i > 0) {
      EXPECT_GE(samples[i].t_s, samples[i - 1].t_s) << i;   // no day jump at the wrap
    }
  }
  const LinkCountersSnapshot c = driver.Counters();
  EXPECT_EQ(c.gaps, 1u);
  EXPECT_GE(c.malformed, 4u);
  EXPECT_EQ(c.checksum_failures, 0u);
  EXPECT_EQ(driver.Health(samples.back().t_arrival_s).health, DeviceHealth::kOk);
  EXPECT_EQ(driver.Health(samples.back().t_arrival_s + 100.0).health, DeviceHealth::kStale);

  // A sample whose status word has the self-test bit clear and x clipping.
  device.Write(MtData2Frame(Sample{111, 400, {50.f, 0.f, 0.f}, {0.f, 0.f, 0.f}, 0x0102}));
  const std::vector<hal::ImuSample> faulty = DrainN(driver, 1);
  ASSERT_EQ(faulty.size(), 1u);
  const hal::DeviceStatus fault = driver.Health(faulty[0].t_arrival_s);
  EXPECT_EQ(fault.health, DeviceHealth::kFault);
  EXPECT_TRUE(Contains(fault.detail, "self-test failed")) << fault.detail;
  EXPECT_TRUE(Contains(fault.detail, "accelerometer clipping on x")) << fault.detail;

  // A bad checksum is counted, the next sample still arrives.
  Bytes bad = MtData2Frame(Sample{112, 440, {1.f, 2.f, 3.f}, {}, 0x3});
  bad.back() ^= 0x5A;
  device.Write(bad);
  device.Write(MtData2Frame(Sample{113, 480, {4.f, 5.f, 6.f}, {}, 0x3}));
  const std::vector<hal::ImuSample> after = DrainN(driver, 1);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].specific_force_mps2[0], 4.0);
  EXPECT_EQ(driver.Counters().checksum_failures, 1u);
  EXPECT_EQ(driver.Counters().gaps, 2u);   // 112 was lost
  EXPECT_EQ(driver.Health(after[0].t_arrival_s).health, DeviceHealth::kOk);

  // The device goes away.
  device.Close();
  EXPECT_TRUE(WaitFor([&] { return Contains(driver.Health(clock.Now()).detail, "line gone"); }));
  EXPECT_EQ(driver.Health(clock.Now()).health, DeviceHealth::kFault);
  driver.Stop();
  driver.Stop();
  EXPECT_EQ(driver.Health(clock.Now()).detail, "not started");
}

TEST(MtiDriver, SilentDeviceMakesStartThrowAfterTheRetries) {
  FakeMti device({-1, false});
  RobotClock clock;
  clock.Start();
  MtiDriver::Params p = ParamsFor(device.path());
  p.command_retries = 4;
  p.command_timeout_s = 0.02;
  MtiDriver driver(p, clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_TRUE(Contains(what, device.path())) << what;
  EXPECT_TRUE(Contains(what, "GoToConfig (0x30)")) << what;
  EXPECT_TRUE(Contains(what, "4 attempt")) << what;
  EXPECT_TRUE(WaitFor([&] { return device.Count(kGoToConfigCmd) >= 4; }));
  EXPECT_EQ(device.Count(kGoToConfigCmd), 4);
  EXPECT_EQ(device.Count(kReqDidCmd), 0);
  EXPECT_EQ(driver.Health(clock.Now()).health, DeviceHealth::kFault);
}

TEST(MtiDriver, ErrorAnswerMakesStartThrowNamingCommandAndCode) {
  FakeMti device({0, true});
  RobotClock clock;
  clock.Start();
  MtiDriver driver(ParamsFor(device.path()), clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_TRUE(Contains(what, "SetOutputConfiguration (0xC0)")) << what;
  EXPECT_TRUE(Contains(what, "0x21 (invalid parameter)")) << what;
  EXPECT_EQ(device.Count(kReqConfigurationCmd), 0);
}

TEST(MtiDriver, RestartsAfterStop) {
  FakeMti device({0, false});
  RobotClock clock;
  clock.Start();
  MtiDriver driver(ParamsFor(device.path()), clock);
  driver.Start();
  EXPECT_THROW(driver.Start(), std::logic_error);
  driver.Stop();
  driver.Start();
  EXPECT_GE(device.Count(kGoToMeasurementCmd), 2);
  device.Write(MtData2Frame(Sample{7, 10000, {0.f, 0.f, 9.81f}, {0.f, 0.f, 0.25f}, 0x3}));
  const std::vector<hal::ImuSample> samples = DrainN(driver, 1);
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_EQ(samples[0].specific_force_mps2[2], static_cast<double>(9.81f));
  EXPECT_EQ(samples[0].angular_velocity_radps[2], 0.25);
  driver.Stop();
}

TEST(MtiDriver, MissingLineThrowsNamingThePath) {
  RobotClock clock;
  MtiDriver driver(ParamsFor("/nonexistent/waco-mti"), clock);
  const std::string what = WhatThrown<std::runtime_error>([&] { driver.Start(); });
  EXPECT_TRUE(Contains(what, "/nonexistent/waco-mti")) << what;
  EXPECT_EQ(driver.Health(0.0).detail, "not started");
}

TEST(MtiDriver, ParamsAreValidatedNamingTheField) {
  const auto refused = [](const std::function<void(MtiDriver::Params&)>& change, const std::string& field) {
    MtiDriver::Params p;
    p.device_path = "/dev/ttyUSB0";
    change(p);
    try {
      p.Validate();
    } catch (const std::invalid_argument& e) {
      return Contains(e.what(), field);
    }
    return false;
  };
  EXPECT_TRUE(refused([](auto& p) { p.device_path.clear(); }, "device_path"));
  EXPECT_TRUE(refused([](auto& p) { p.baud = 12345; }, "baud = 12345"));
  EXPECT_TRUE(refused([](auto& p) { p.imu_rate_hz = 0; }, "imu_rate_hz"));
  EXPECT_TRUE(refused([](auto& p) { p.imu_rate_hz = 250.5; }, "imu_rate_hz"));
  EXPECT_TRUE(refused([](auto& p) { p.stale_after_s = 0; }, "stale_after_s"));
  EXPECT_TRUE(refused([](auto& p) { p.command_timeout_s = -1; }, "command_timeout_s"));
  EXPECT_TRUE(refused([](auto& p) { p.command_retries = 0; }, "command_retries"));
  MtiDriver::Params ok;
  ok.device_path = "/dev/ttyUSB0";
  EXPECT_NO_THROW(ok.Validate());
}

}  // namespace
}  // namespace waco::drivers::xsens
