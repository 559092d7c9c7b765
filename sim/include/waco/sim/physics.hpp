#pragma once
// Physics: ownership of the MuJoCo model and data of one simulated world, and
// the few truth quantities the sensor models and ground truth read from it.
//
// The model is const after loading; mjData is mutated only by Step() and by
// SetState(). MuJoCo's error handler is replaced process-wide: an error aborts
// with its message (MuJoCo's C engine cannot be unwound), a warning (e.g. a
// diverging simulation) is counted and logged, and Warnings() exposes the count.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <vector>

namespace waco::sim {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// Installs the process-wide MuJoCo error/warning handlers (idempotent).
void InstallMujocoHandlers();
// Number of MuJoCo warnings since process start, and the last message.
int MujocoWarningCount();
std::string LastMujocoWarning();

class Physics {
 public:
  // Compiles MJCF text; throws std::runtime_error with MuJoCo's message.
  explicit Physics(const std::string& mjcf_xml);

  const mjModel* model() const { return model_.get(); }
  mjData* data() const { return data_.get(); }
  double timestep_s() const { return model_->opt.timestep; }

  // Places the free base at (x, y, z) with heading yaw and level, sets the arm
  // joint positions, zeroes velocities and runs mj_forward.
  void ResetBase(double x_m, double y_m, double z_m, double yaw_rad, const std::array<double, 6>& arm_q_rad);
  void Step() { mj_step(model_.get(), data_.get()); }

  // Ids; throw std::out_of_range naming the missing element.
  int BodyId(const std::string& name) const;
  int JointId(const std::string& name) const;
  int ActuatorId(const std::string& name) const;
  int SensorAdr(const std::string& name) const;
  int GeomBody(int geom) const { return model_->geom_bodyid[geom]; }

  Eigen::Isometry3d BodyPose(int body) const;
  double JointPosition(int joint) const { return data_->qpos[model_->jnt_qposadr[joint]]; }
  double JointVelocity(int joint) const { return data_->qvel[model_->jnt_dofadr[joint]]; }
  // Sum of the passive (gravity, Coriolis) forces at a joint's dof: qfrc_bias.
  double JointBias(int joint) const { return data_->qfrc_bias[model_->jnt_dofadr[joint]]; }

 private:
  std::unique_ptr<mjModel, MjModelDeleter> model_;
  std::unique_ptr<mjData, MjDataDeleter> data_;
};

}  // namespace waco::sim
