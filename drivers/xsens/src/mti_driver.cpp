#include "waco/drivers/xsens/mti_driver.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "waco/drivers/health_text.hpp"

namespace waco::drivers::xsens {

namespace {

constexpr double kReadTimeoutS = 0.05;                 // the I/O thread sees Stop() within this
constexpr std::size_t kReadChunkBytes = 4096;
constexpr std::uint16_t kCounterRestartJump = 0x8000;  // a counter jump this large is a restart, not a gap
constexpr double kMaxOutputFrequencyHz = 65534.0;      // 0xFFFF means "every sample"
constexpr std::array<int, 8> kBauds = {9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600};

std::string Hex(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof(text), "0x%04X", static_cast<unsigned>(v));
  return text;
}

std::string Describe(const std::vector<OutputConfig>& list) {
  std::string s;
  for (const OutputConfig& o : list) s += (s.empty() ? "" : " ") + Hex(o.data_id);
  return "[" + s + "]";
}

bool SameDataIds(const std::vector<OutputConfig>& a, const std::vector<OutputConfig>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].data_id != b[i].data_id) return false;
  return true;
}

void RequirePositive(double v, const char* field) {
  if (!(v > 0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("MtiDriver::Params.") + field + " = " + std::to_string(v) +
                                ": must be > 0 and finite");
}

}  // namespace

void MtiDriver::Params::Validate() const {
  if (device_path.empty()) throw std::invalid_argument("MtiDriver::Params.device_path is empty");
  bool known_baud = false;
  for (int b : kBauds) known_baud = known_baud || b == baud;
  if (!known_baud)
    throw std::invalid_argument("MtiDriver::Params.baud = " + std::to_string(baud) +
                                ": must be one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600");
  if (!(imu_rate_hz >= 1 && imu_rate_hz <= kMaxOutputFrequencyHz) || imu_rate_hz != std::floor(imu_rate_hz))
    throw std::invalid_argument("MtiDriver::Params.imu_rate_hz = " + std::to_string(imu_rate_hz) +
                                ": must be a whole number of Hz in 1..65534");
  RequirePositive(stale_after_s, "stale_after_s");
  RequirePositive(command_timeout_s, "command_timeout_s");
  if (command_retries < 1)
    throw std::invalid_argument("MtiDriver::Params.command_retries = " + std::to_string(command_retries) +
                                ": must be >= 1");
}

MtiDriver::MtiDriver(const Params& params, const RobotClock& clock)
    : params_(params), clock_(clock), mapper_(ClockMapper::Params{kSampleTimeFineWrapS}) {
  params_.Validate();
}

MtiDriver::~MtiDriver() { Stop(); }

std::vector<OutputConfig> MtiDriver::OutputList() const {
  const auto rate = static_cast<std::uint16_t>(params_.imu_rate_hz);
  return {{kPacketCounterId, kFrequencyEverySample},
          {kSampleTimeFineId, kFrequencyEverySample},
          {kAccelerationId, rate},
          {kRateOfTurnId, rate},
          {kStatusWordId, kFrequencyEverySample}};
}

void MtiDriver::Start() {
  if (running_.load()) throw std::logic_error(params_.device_path + ": MtiDriver::Start called twice");
  line_ = common::OpenSerial(params_.device_path, params_.baud);
  parser_.Reset();
  mapper_ = ClockMapper(ClockMapper::Params{kSampleTimeFineWrapS});
  have_counter_ = false;
  link_gone_ = false;
  have_status_ = false;
  last_sample_s_ = -1.0;
  try {
    Handshake();
  } catch (...) {
    line_.Close();
    throw;
  }
  start_s_ = clock_.Now();
  stop_ = false;
  running_ = true;
  thread_ = std::thread(&MtiDriver::Run, this);
}

void MtiDriver::Stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  line_.Close();
  running_ = false;
}

void MtiDriver::Handshake() {
  const std::string& path = params_.device_path;
  Command(EncodeGoToConfig(), kGoToConfig, params_.command_retries);

  const Message did = Command(EncodeReqDid(), kReqDid, kCommandAttempts);
  const auto id = DecodeDeviceId(did);
  if (!id)
    throw std::runtime_error(path + ": DeviceID (0x01) has " + std::to_string(did.data.size()) +
                             " data bytes, expected 4");
  device_id_ = *id;

  const std::vector<OutputConfig> outputs = OutputList();
  const Message echo = Command(EncodeSetOutputConfiguration(outputs), kSetOutputConfiguration, kCommandAttempts);
  const auto accepted = DecodeOutputConfiguration(echo);
  if (!accepted || !SameDataIds(*accepted, outputs))
    throw std::runtime_error(path + ": SetOutputConfiguration (0xC0): the device accepted " +
                             (accepted ? Describe(*accepted) : "a malformed list") + " instead of " +
                             Describe(outputs));

  const Message cfg = Command(EncodeReqConfiguration(), kReqConfiguration, kCommandAttempts);
  const auto configuration = DecodeConfiguration(cfg);
  if (!configuration)
    throw std::runtime_error(path + ": Configuration (0x0D) has " + std::to_string(cfg.data.size()) +
                             " data bytes, expected " + std::to_string(kConfigurationBytes));
  configuration_ = *configuration;

  Command(EncodeGoToMeasurement(), kGoToMeasurement, kCommandAttempts);
}

Message MtiDriver::Command(const std::vector<std::uint8_t>& bytes, std::uint8_t mid, int attempts) {
  const std::string& path = params_.device_path;
  Message answer;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    if (!line_.WriteAll(bytes.data(), bytes.size()))
      throw std::runtime_error(path + ": cannot send " + MidName(mid) + ": " + line_.error());
    ++counters_.sent;
    if (!AwaitAnswer(mid, params_.command_timeout_s, answer)) continue;
    if (answer.mid == kError) {
      const auto code = DecodeError(answer);
      throw std::runtime_error(path + ": " + MidName(mid) + " was answered by Error (0x42) " +
                               (code ? "code " + ErrorCodeName(*code) : std::string("without a code")));
    }
    return answer;
  }
  throw std::runtime_error(path + ": no answer to " + MidName(mid) + " after " + std::to_string(attempts) +
                           " attempt(s), " + FormatSeconds(params_.command_timeout_s) + " each");
}

bool MtiDriver::AwaitAnswer(std::uint8_t mid, double timeout_s, Message& answer) {
  const auto t0 = std::chrono::steady_clock::now();   // the robot clock may not run yet
  for (;;) {
    while (parser_.Next(answer)) {
      ++counters_.frames;
      if (answer.mid == AckOf(mid) || answer.mid == kError) {
        SyncParserCounters();
        return true;
      }
      ++counters_.dropped;   // a sample still streaming, a late answer to an earlier send
    }
    SyncParserCounters();
    const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (waited_s >= timeout_s) return false;
    if (ReadChunk(timeout_s - waited_s) < 0)
      throw std::runtime_error(params_.device_path + ": the line went away while waiting for the answer to " +
                               MidName(mid) + ": " + line_.error());
  }
}

long MtiDriver::ReadChunk(double timeout_s) {
  std::array<std::uint8_t, kReadChunkBytes> buf;
  const long n = line_.Read(buf.data(), buf.size(), timeout_s);
  if (n > 0) {
    counters_.bytes += static_cast<std::uint64_t>(n);
    last_read_arrival_s_ = clock_.Now();
    parser_.Feed(buf.data(), static_cast<std::size_t>(n));
  }
  return n;
}

void MtiDriver::SyncParserCounters() {
  const XbusParserStats& s = parser_.stats();
  counters_.checksum_failures += s.checksum_failures - synced_.checksum_failures;
  counters_.malformed += s.skipped_bytes - synced_.skipped_bytes;
  synced_ = s;
}

void MtiDriver::Run() {
  try {
    Message m;
    while (!stop_.load()) {
      while (parser_.Next(m)) {
        ++counters_.frames;
        HandleMessage(m, last_read_arrival_s_);
      }
      SyncParserCounters();
      if (ReadChunk(kReadTimeoutS) < 0) {
        std::lock_guard<std::mutex> lock(mutex_);
        link_error_ = line_.error();
        link_gone_ = true;
        return;
      }
    }
  } catch (const std::exception& e) {   // nothing above throws but allocation; never leave the thread by it
    std::lock_guard<std::mutex> lock(mutex_);
    link_error_ = std::string("I/O thread stopped: ") + e.what();
    link_gone_ = true;
  }
}

void MtiDriver::HandleMessage(const Message& m, double arrival_s) {
  if (m.mid != kMtData2) {
    ++counters_.dropped;
    return;
  }
  const auto d = DecodeMtData2(m);
  if (!d) {
    ++counters_.malformed;
    return;
  }
  HandleSample(*d, arrival_s);
}

void MtiDriver::HandleSample(const MtData2& d, double arrival_s) {
  if (d.status_word) {
    status_word_ = *d.status_word;
    have_status_ = true;
  }
  if (d.packet_counter) CountGap(*d.packet_counter);
  if (!d.acceleration_mps2 || !d.rate_of_turn_radps) {
    ++counters_.dropped;
    return;
  }
  hal::ImuSample s;
  s.t_arrival_s = arrival_s;
  s.t_s = d.sample_time_fine ? mapper_.ToRobot(SampleTimeFineToSeconds(*d.sample_time_fine), arrival_s) : arrival_s;
  for (int i = 0; i < 3; ++i) {
    s.specific_force_mps2[i] = (*d.acceleration_mps2)[i];
    s.angular_velocity_radps[i] = (*d.rate_of_turn_radps)[i];
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_.size() >= kMaxPendingSamples)
      ++counters_.dropped;
    else
      pending_.push_back(s);
  }
  last_sample_s_ = arrival_s;
}

void MtiDriver::CountGap(std::uint16_t counter) {
  if (have_counter_) {
    const auto missing = static_cast<std::uint16_t>(counter - last_counter_ - 1);
    if (missing < kCounterRestartJump) counters_.gaps += missing;
  }
  have_counter_ = true;
  last_counter_ = counter;
}

void MtiDriver::Drain(std::vector<hal::ImuSample>& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  out.insert(out.end(), pending_.begin(), pending_.end());
  pending_.clear();
}

LinkCountersSnapshot MtiDriver::Counters() const { return Snapshot(counters_); }

hal::DeviceStatus MtiDriver::Health(double now_s) const {
  using hal::DeviceHealth;
  if (!running_.load()) return {DeviceHealth::kFault, "not started"};
  if (link_gone_.load()) {
    std::lock_guard<std::mutex> lock(mutex_);
    return {DeviceHealth::kFault, params_.device_path + ": line gone: " + link_error_};
  }
  const double last_s = last_sample_s_.load();
  if (last_s < 0) {
    const double since_start_s = now_s - start_s_.load();
    if (since_start_s > params_.stale_after_s)
      return {DeviceHealth::kStale, "no MTData2 since Start (" + FormatSeconds(since_start_s) + ")"};
  } else if (now_s - last_s > params_.stale_after_s) {
    return {DeviceHealth::kStale, "no MTData2 for " + FormatSeconds(now_s - last_s)};
  }
  if (have_status_.load()) {
    std::string fault = DescribeStatusFault(status_word_.load());
    if (!fault.empty()) return {DeviceHealth::kFault, fault};
  }
  return {};
}

}  // namespace waco::drivers::xsens
