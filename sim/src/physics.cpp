#include "waco/sim/physics.hpp"

#include <spdlog/spdlog.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace waco::sim {

namespace {
std::atomic<int> g_warning_count{0};
std::mutex g_warning_mutex;
std::string g_last_warning;

void OnMujocoError(const char* msg) {
  std::fprintf(stderr, "MuJoCo error: %s\n", msg);
  std::fflush(stderr);
  std::abort();
}

void OnMujocoWarning(const char* msg) {
  ++g_warning_count;
  {
    std::lock_guard<std::mutex> lock(g_warning_mutex);
    g_last_warning = msg;
  }
  spdlog::warn("MuJoCo warning: {}", msg);
}
}  // namespace

void InstallMujocoHandlers() {
  mju_user_error = OnMujocoError;
  mju_user_warning = OnMujocoWarning;
}

int MujocoWarningCount() { return g_warning_count.load(); }
std::string LastMujocoWarning() {
  std::lock_guard<std::mutex> lock(g_warning_mutex);
  return g_last_warning;
}

Physics::Physics(const std::string& xml) {
  InstallMujocoHandlers();
  // The MJCF lives in memory only: hand it to the compiler through a VFS.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* fname = "waco_twin.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), fname, static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo VFS: cannot allocate the model file");
  const int idx = mj_findFileVFS(vfs.get(), fname);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char err[1024] = {0};
  mjModel* m = mj_loadXML(fname, vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("MuJoCo could not compile the generated model: ") + err);
  if (err[0]) spdlog::warn("MuJoCo compiler: {}", err);
  model_.reset(m);
  data_.reset(mj_makeData(m));
  if (!data_) throw std::runtime_error("MuJoCo: mj_makeData failed");
}

void Physics::ResetBase(double x, double y, double z, double yaw, const std::array<double, 6>& arm_q) {
  mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  const int free = JointId("base_free");
  const int a = m->jnt_qposadr[free];
  d->qpos[a + 0] = x;
  d->qpos[a + 1] = y;
  d->qpos[a + 2] = z;
  d->qpos[a + 3] = std::cos(0.5 * yaw);
  d->qpos[a + 4] = 0.0;
  d->qpos[a + 5] = 0.0;
  d->qpos[a + 6] = std::sin(0.5 * yaw);
  for (int i = 0; i < 6; ++i) d->qpos[m->jnt_qposadr[JointId("j" + std::to_string(i + 1))]] = arm_q[i];
  mj_forward(m, d);
}

namespace {
int IdOrThrow(const mjModel* m, mjtObj type, const std::string& name, const char* what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::out_of_range(std::string("MuJoCo model has no ") + what + " '" + name + "'");
  return id;
}
}  // namespace

int Physics::BodyId(const std::string& name) const { return IdOrThrow(model_.get(), mjOBJ_BODY, name, "body"); }
int Physics::JointId(const std::string& name) const { return IdOrThrow(model_.get(), mjOBJ_JOINT, name, "joint"); }
int Physics::ActuatorId(const std::string& name) const {
  return IdOrThrow(model_.get(), mjOBJ_ACTUATOR, name, "actuator");
}
int Physics::SensorAdr(const std::string& name) const {
  return model_->sensor_adr[IdOrThrow(model_.get(), mjOBJ_SENSOR, name, "sensor")];
}

Eigen::Isometry3d Physics::BodyPose(int body) const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const mjtNum* p = data_->xpos + 3 * body;
  const mjtNum* R = data_->xmat + 9 * body;
  T.translation() << p[0], p[1], p[2];
  T.linear() << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
  return T;
}

}  // namespace waco::sim
