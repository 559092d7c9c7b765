#include "waco/hal_iface/multiplexer.hpp"

#include <iterator>

namespace waco::hal {

class Multiplexer::Client final : public RobotInterface {
 public:
  Client(Multiplexer& mux, std::string name, Streams streams)
      : mux_(mux), name_(std::move(name)), streams_(streams) {}
  Status Configure() override {
    return mux_.robot_.State() == LifecycleState::kUnconfigured ? mux_.robot_.Configure() : Status::kOk;
  }
  Status Activate() override {
    return mux_.robot_.State() == LifecycleState::kActive ? Status::kOk : mux_.robot_.Activate();
  }
  Status Deactivate() override { return mux_.robot_.Deactivate(); }
  Status Read(Readings& out) noexcept override {
    const Status st = mux_.Pull();
    std::swap(out, buffer_);
    buffer_.Clear();
    buffer_.devices = out.devices;
    out.t_s = mux_.robot_.Now();
    return st;
  }
  Status Write(const Commands& commands) noexcept override { return mux_.robot_.Write(commands); }
  Status TriggerLaserDistance(std::uint32_t& id) noexcept override { return mux_.robot_.TriggerLaserDistance(id); }
  double Now() const noexcept override { return mux_.robot_.Now(); }
  HardwareInfo Info() const override { return mux_.robot_.Info(); }
  LifecycleState State() const noexcept override { return mux_.robot_.State(); }
  std::string LastError() const override { return mux_.robot_.LastError(); }

  // Copies what this client consumes of r; moves it when `take` (r is then
  // left with moved-from streams).
  void Append(Readings& r, bool take) {
    AppendStream(Streams::kImu, buffer_.imu, r.imu, take);
    AppendStream(Streams::kWheelEncoders, buffer_.wheel_encoders, r.wheel_encoders, take);
    AppendStream(Streams::kLidar, buffer_.lidar_scans, r.lidar_scans, take);
    AppendStream(Streams::kLaserDistance, buffer_.laser_distances, r.laser_distances, take);
    if (r.arm && Has(streams_, Streams::kArm)) buffer_.arm = r.arm;
    buffer_.devices = r.devices;   // a state: the latest
  }

 private:
  template <class T>
  void AppendStream(Streams s, std::vector<T>& to, std::vector<T>& from, bool take) {
    if (!Has(streams_, s)) return;
    if (!take) {
      to.insert(to.end(), from.begin(), from.end());
    } else if (to.empty()) {
      to.swap(from);
    } else {
      to.insert(to.end(), std::make_move_iterator(from.begin()), std::make_move_iterator(from.end()));
    }
  }
  Multiplexer& mux_;
  std::string name_;
  Streams streams_;
  Readings buffer_;
};

Multiplexer::Multiplexer(RobotInterface& robot) : robot_(robot) {}
Multiplexer::~Multiplexer() = default;

RobotInterface& Multiplexer::NewClient(const std::string& name, Streams streams) {
  clients_.push_back(std::make_unique<Client>(*this, name, streams));
  return *clients_.back();
}

Status Multiplexer::Pull() {
  const Status st = robot_.Read(scratch_);   // the robot's Read clears it first
  for (std::size_t i = 0; i < clients_.size(); ++i) clients_[i]->Append(scratch_, i + 1 == clients_.size());
  return st;
}

}  // namespace waco::hal
