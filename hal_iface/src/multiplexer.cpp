#include "waco/hal_iface/multiplexer.hpp"

namespace waco::hal {

class Multiplexer::Client final : public RobotInterface {
 public:
  Client(Multiplexer& mux, std::string name) : mux_(mux), name_(std::move(name)) {}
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

  void Append(const Readings& r) {
    buffer_.imu.insert(buffer_.imu.end(), r.imu.begin(), r.imu.end());
    buffer_.wheel_encoders.insert(buffer_.wheel_encoders.end(), r.wheel_encoders.begin(), r.wheel_encoders.end());
    buffer_.lidar_scans.insert(buffer_.lidar_scans.end(), r.lidar_scans.begin(), r.lidar_scans.end());
    buffer_.laser_distances.insert(buffer_.laser_distances.end(), r.laser_distances.begin(), r.laser_distances.end());
    if (r.arm) buffer_.arm = r.arm;
    buffer_.devices = r.devices;   // a state: the latest
  }

 private:
  Multiplexer& mux_;
  std::string name_;
  Readings buffer_;
};

Multiplexer::Multiplexer(RobotInterface& robot) : robot_(robot) {}
Multiplexer::~Multiplexer() = default;

RobotInterface& Multiplexer::NewClient(const std::string& name) {
  clients_.push_back(std::make_unique<Client>(*this, name));
  return *clients_.back();
}

Status Multiplexer::Pull() {
  const Status st = robot_.Read(scratch_);
  for (auto& c : clients_) c->Append(scratch_);
  return st;
}

}  // namespace waco::hal
