#pragma once
// The stack's components as the lockstep executor drives them, and the runner's
// measurements of them against ground truth (which the stack never sees).

#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "waco/estimation/estimator_node.hpp"
#include "waco/manager/manager.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/hal_iface/robot_interface.hpp"
#include "waco/runner/lockstep.hpp"
#include "waco/runner/recorder.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

// The estimator node's tick period in every run (s): it reads the robot and
// runs what is due (its MHE runs at its own rate within; estimation.md).
inline constexpr double kEstimatorPeriodS = 0.01;

// Reads the robot and runs the estimator node.
// The scenario's estimator, initialized at the rough start pose the stack is
// given (the true start plus stack.initial_pose_error).
std::unique_ptr<estimation::EstimatorNode> MakeEstimatorNode(const Scenario& s, const common::RobotModel& robot,
                                                             double wheel_encoder_ticks_per_rev);

class EstimatorComponent final : public Component {
 public:
  EstimatorComponent(hal::RobotInterface& robot, std::unique_ptr<estimation::EstimatorNode> node)
      : robot_(robot), node_(std::move(node)) {}
  void Tick(double t_s) override;
  const estimation::EstimatorNode& node() const { return *node_; }
  estimation::EstimatorNode& mutable_node() { return *node_; }   // e.g. to observe its ICP results

 private:
  hal::RobotInterface& robot_;
  std::unique_ptr<estimation::EstimatorNode> node_;
  hal::Readings readings_;
};

// Compares the estimate handed to the controller with ground truth at a fixed rate
// and writes log/estimate.csv.
class EstimatorMetrics final : public Component {
 public:
  EstimatorMetrics(const TruthView& sim, const estimation::EstimatorNode& node, const MetricsParams& params,
                   const std::string& log_dir, double flush_every_s);
  void Tick(double t_s) override;
  nlohmann::json Summary() const;

 private:
  struct Sample {
    double t, pos_err, yaw_err;
    Eigen::Vector3d p_est;
    double v_true_mps;   // the base's true speed, for the stops after a lost estimate
  };
  const TruthView& sim_;
  const estimation::EstimatorNode& node_;
  MetricsParams params_;
  std::ofstream out_;
  FlushClock flush_;
  std::vector<Sample> samples_;
};

}  // namespace waco::runner
