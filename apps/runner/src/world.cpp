#include "waco/runner/world.hpp"

#include <stdexcept>

#include "waco/common/random.hpp"

namespace waco::runner {

World LoadWorld(const sim::Site& site, const sim::AsBuiltSpec& spec, std::uint64_t surface_seed) {
  return {common::RobotModel::LoadUrdf(common::DefaultUrdfPath()), sim::LoadDriveParams(sim::DefaultDrivesPath()),
          std::make_shared<const sim::AsBuiltWorld>(site, spec, surface_seed)};
}

World LoadWorld(const Scenario& s) { return LoadWorld(s.site, s.as_built, common::DeriveSeed(s.seed, "surface")); }

SimRig::SimRig(const World& world, const sim::SimParams& params, const sim::StartPose& start, std::uint64_t seed,
               const RecordParams& record, const std::string& log_dir, mcap::Bus* bus)
    : sim(world.robot, world.drives, world.as_built, params, start, seed), rec(sim, record, log_dir, bus), mux(rec) {
  if (rec.Configure() != hal::Status::kOk || rec.Activate() != hal::Status::kOk)
    throw std::runtime_error("simulated robot failed to activate: " + rec.LastError());
}

}  // namespace waco::runner
