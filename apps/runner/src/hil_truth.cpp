#include "waco/runner/hil_truth.hpp"

#include <spdlog/spdlog.h>

namespace waco::runner {

namespace {
constexpr double kConnectTimeout_s = 10.0;
constexpr double kReadPoll_s = 0.05;
constexpr std::size_t kMaxLineBytes = 1 << 16;   // a truth line is about 1 kB
}  // namespace

HilTruth::HilTruth(const common::Endpoint& truth, std::shared_ptr<const sim::AsBuiltWorld> world,
                   const hal::RobotInterface& clock, double physics_timestep_s)
    : stream_(common::TcpConnect(truth, kConnectTimeout_s)),
      world_(std::move(world)),
      clock_(clock),
      timestep_s_(physics_timestep_s) {
  reader_ = std::thread([this] { ReadLoop(); });
}

HilTruth::~HilTruth() {
  stop_.store(true);
  if (reader_.joinable()) reader_.join();
}

void HilTruth::ReadLoop() {
  std::string partial;
  char buf[8192];
  while (!stop_.load()) {
    const long n = stream_.Read(buf, sizeof(buf), kReadPoll_s);
    if (n < 0) {
      broken_.store(true);
      return;
    }
    const double arrival = clock_.Now();
    std::vector<Line> lines;
    for (long i = 0; i < n; ++i) {
      if (buf[i] != '\n') {
        if (partial.size() < kMaxLineBytes) partial.push_back(buf[i]);
        continue;
      }
      lines.push_back({std::move(partial), arrival});
      partial.clear();
    }
    if (lines.empty()) continue;
    std::lock_guard<std::mutex> lock(mu_);
    for (auto& l : lines) inbox_.push_back(std::move(l));
  }
}

void HilTruth::Apply(const emulator::TruthRecord& rec, double arrival_s) {
  using Type = emulator::TruthRecord::Type;
  switch (rec.type) {
    case Type::kTruth: {
      sim::GroundTruth g = rec.truth;
      g.t_s = mapper_.ToRobot(rec.t_s, arrival_s);
      latest_ = g;
      ++samples_;
      for (const auto& f : observers_) f(g);
      break;
    }
    case Type::kDot: {
      sim::DotEvent d = rec.dot;
      d.t_s = rec.t_s + mapper_.offset_s();
      dots_.push_back(d);
      break;
    }
    case Type::kContact: {
      sim::ContactEvent c = rec.contact;
      c.t_s = rec.t_s + mapper_.offset_s();
      contacts_.push_back(c);
      break;
    }
    case Type::kClearance: clearance_[rec.body] = rec.min_m; break;
    case Type::kWarning: ++warnings_; break;
    case Type::kEnd:
      ended_ = true;
      end_reason_ = rec.text;
      break;
  }
}

void HilTruth::Pump() {
  std::vector<Line> lines;
  {
    std::lock_guard<std::mutex> lock(mu_);
    lines.swap(inbox_);
  }
  for (const Line& l : lines) {
    try {
      Apply(emulator::DecodeTruthLine(l.text), l.arrival_s);
    } catch (const std::exception& e) {
      if (bad_lines_.fetch_add(1) == 0) spdlog::warn("ground-truth channel: {}", e.what());
    }
  }
  if (broken_.load() && !ended_) {
    ended_ = true;
    end_reason_ = "the emulator's ground-truth channel closed";
  }
}

}  // namespace waco::runner
