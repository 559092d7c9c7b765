// Estimator residuals: zero at ground truth, and Jacobians (Ceres autodiff, in the
// tangent space) equal to central finite differences through the manifold.

#include "waco/estimation/factors.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "waco/common/random.hpp"

namespace waco::estimation {
namespace {

using StateArray = std::array<double, kStateSize>;

StateArray RandomState(common::Rng& rng) {
  NavState s;
  s.p = Eigen::Vector3d(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(0, 2));
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(rng.Uniform(-3, 3), Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized()));
  s.v = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  s.bg = 0.01 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  s.ba = 0.05 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
  StateArray x;
  s.ToArray(x.data());
  return x;
}

// Tangent-space Jacobians of `cost` at `states`: analytic (autodiff) versus
// central differences of Plus(x, +-h e_k).
void ExpectJacobiansMatchFiniteDifferences(const ceres::CostFunction& cost, std::vector<StateArray> states,
                                           double tol = 1e-6) {
  const StateManifold manifold;
  const int m = cost.num_residuals();
  std::vector<const double*> params;
  for (auto& s : states) params.push_back(s.data());
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, kStateSize, Eigen::RowMajor>> Ja(states.size());
  std::vector<double*> jp;
  for (auto& J : Ja) {
    J.resize(m, kStateSize);
    jp.push_back(J.data());
  }
  Eigen::VectorXd r(m);
  ASSERT_TRUE(cost.Evaluate(params.data(), r.data(), jp.data()));
  for (std::size_t b = 0; b < states.size(); ++b) {
    Eigen::Matrix<double, kStateSize, kTangentSize, Eigen::RowMajor> P;
    manifold.PlusJacobian(states[b].data(), P.data());
    const Eigen::MatrixXd analytic = Ja[b] * P;
    Eigen::MatrixXd numeric(m, kTangentSize);
    const double h = 1e-6;
    for (int k = 0; k < kTangentSize; ++k) {
      double d[kTangentSize] = {0};
      StateArray plus, minus;
      d[k] = h;
      manifold.Plus(states[b].data(), d, plus.data());
      d[k] = -h;
      manifold.Plus(states[b].data(), d, minus.data());
      Eigen::VectorXd rp(m), rm(m);
      std::vector<const double*> pp = params, pm = params;
      pp[b] = plus.data();
      pm[b] = minus.data();
      cost.Evaluate(pp.data(), rp.data(), nullptr);
      cost.Evaluate(pm.data(), rm.data(), nullptr);
      numeric.col(k) = (rp - rm) / (2 * h);
    }
    const double scale = std::max(1.0, analytic.cwiseAbs().maxCoeff());
    EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff() / scale, tol) << "block " << b << "\nanalytic\n"
                                                                       << analytic << "\nnumeric\n" << numeric;
  }
}

// Integrates a known motion (constant body rates and specific force) both ways.
struct Motion {
  Eigen::Vector3d w{0.2, -0.1, 0.5}, f{0.3, 0.1, 9.9};
};

TEST(ImuPreintegration, MatchesDirectIntegration) {
  const Motion mo;
  ImuNoise noise;
  ImuPreintegration pre;
  pre.Reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), p = Eigen::Vector3d::Zero();
  const double dt = 0.004;
  for (int i = 0; i < 25; ++i) {
    pre.Integrate(dt, mo.w, mo.f, noise);
    p += v * dt + 0.5 * R * mo.f * dt * dt;
    v += R * mo.f * dt;
    R = R * common::ExpSO3<double>(Eigen::Vector3d(mo.w * dt));
  }
  EXPECT_NEAR(pre.dt(), 0.1, 1e-12);
  EXPECT_LT((pre.dR() - R).norm(), 1e-12);
  EXPECT_LT((pre.dv() - v).norm(), 1e-12);
  EXPECT_LT((pre.dp() - p).norm(), 1e-12);
  // The covariance grows like the noise density squared times time.
  const double sg = noise.noise_inflation * noise.gyro_noise_density;
  EXPECT_NEAR(pre.covariance()(0, 0), sg * sg * 0.1, 0.1 * sg * sg * 0.1);
}

TEST(ImuPreintegration, BiasJacobiansPredictReintegration) {
  const Motion mo;
  ImuNoise noise;
  ImuPreintegration a, b;
  const Eigen::Vector3d dbg(0.003, -0.002, 0.001), dba(0.02, 0.01, -0.03);
  a.Reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  b.Reset(dbg, dba);
  for (int i = 0; i < 25; ++i) {
    a.Integrate(0.004, mo.w, mo.f, noise);
    b.Integrate(0.004, mo.w, mo.f, noise);
  }
  const Eigen::Matrix3d R_pred = a.dR() * common::ExpSO3<double>(Eigen::Vector3d(a.dR_dbg() * dbg));
  EXPECT_LT(common::RotationAngleBetween(R_pred, b.dR()), 1e-7);
  EXPECT_LT((a.dv() + a.dv_dbg() * dbg + a.dv_dba() * dba - b.dv()).norm(), 1e-6);
  EXPECT_LT((a.dp() + a.dp_dbg() * dbg + a.dp_dba() * dba - b.dp()).norm(), 1e-7);
}

TEST(ImuFactor, ZeroAtTruthAndJacobiansMatch) {
  const Motion mo;
  ImuNoise noise;
  ImuPreintegration pre;
  pre.Reset(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  for (int i = 0; i < 25; ++i) pre.Integrate(0.004, mo.w, mo.f, noise);
  const Eigen::Vector3d g(0, 0, -9.81);
  // State j from i by the true motion.
  NavState si;
  si.p = {1, 2, 0.3};
  si.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  si.v = {0.2, 0.1, 0.0};
  NavState sj = si;
  const Eigen::Matrix3d Ri = si.q.toRotationMatrix();
  sj.q = Eigen::Quaterniond(Ri * pre.dR());
  sj.v = si.v + g * pre.dt() + Ri * pre.dv();
  sj.p = si.p + si.v * pre.dt() + 0.5 * g * pre.dt() * pre.dt() + Ri * pre.dp();
  StateArray xi, xj;
  si.ToArray(xi.data());
  sj.ToArray(xj.data());
  std::unique_ptr<ceres::CostFunction> cost(ImuFactor::Create(pre, g, noise));
  Eigen::Matrix<double, 15, 1> r;
  const double* params[2] = {xi.data(), xj.data()};
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-6);
  common::Rng rng(1);
  for (int k = 0; k < 5; ++k) ExpectJacobiansMatchFiniteDifferences(*cost, {RandomState(rng), RandomState(rng)}, 1e-5);
}

TEST(OdometryFactor, ZeroAtTruthAndJacobiansMatch) {
  common::Rigidd T_imu_base;
  T_imu_base.p = {0, 0, -0.22};
  OdometryMeasurement m;
  m.distance_m = 0.05;
  m.yaw_rad = 0.02;
  m.sigma << 0.01, 0.01, 0.01, 0.01, 0.01, 0.05;
  // Base moved along the chord of the arc.
  common::Rigidd Tbi;
  Tbi.R = common::RotZ(0.3);
  Tbi.p = {2, 1, 0};
  common::Rigidd delta;
  delta.R = common::RotZ(m.yaw_rad);
  delta.p = {m.distance_m * std::cos(m.yaw_rad / 2), m.distance_m * std::sin(m.yaw_rad / 2), 0};
  const common::Rigidd Tbj = Tbi * delta;
  auto to_state = [&](const common::Rigidd& T_building_base) {
    const common::Rigidd T = T_building_base * T_imu_base.Inverse();
    NavState s;
    s.p = T.p;
    s.q = Eigen::Quaterniond(T.R);
    StateArray x;
    s.ToArray(x.data());
    return x;
  };
  StateArray xi = to_state(Tbi), xj = to_state(Tbj);
  std::unique_ptr<ceres::CostFunction> cost(OdometryFactor::Create(m, T_imu_base));
  Eigen::Matrix<double, 6, 1> r;
  const double* params[2] = {xi.data(), xj.data()};
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);
  common::Rng rng(2);
  for (int k = 0; k < 5; ++k) ExpectJacobiansMatchFiniteDifferences(*cost, {RandomState(rng), RandomState(rng)});
}

TEST(PoseFactor, ZeroAtTruthAndJacobiansMatch) {
  common::Rigidd T_imu_lidar;
  T_imu_lidar.p = {-0.26, 0, 0.86};
  common::Rng rng(3);
  const StateArray x = RandomState(rng);
  const NavState s = NavState::FromArray(x.data());
  common::Rigidd T;
  T.R = s.q.toRotationMatrix();
  T.p = s.p;
  Mat6 cov = Mat6::Identity() * 1e-4;
  std::unique_ptr<ceres::CostFunction> cost(PoseFactor::Create(T * T_imu_lidar, cov, T_imu_lidar));
  Eigen::Matrix<double, 6, 1> r;
  const double* params[1] = {x.data()};
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-9);
  for (int k = 0; k < 5; ++k) ExpectJacobiansMatchFiniteDifferences(*cost, {RandomState(rng)});
}

TEST(PriorFactor, ZeroAtLinearizationPointAndJacobiansMatch) {
  common::Rng rng(4);
  const StateArray x0 = RandomState(rng);
  Mat15 S = Mat15::Random();
  std::unique_ptr<ceres::CostFunction> cost(PriorFactor::Create(x0.data(), S, Vec15::Zero()));
  Vec15 r;
  const double* params[1] = {x0.data()};
  ASSERT_TRUE(cost->Evaluate(params, r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-12);
  for (int k = 0; k < 5; ++k) ExpectJacobiansMatchFiniteDifferences(*cost, {RandomState(rng)});
}

TEST(StateManifold, PlusMinusRoundTripAndJacobians) {
  const StateManifold m;
  common::Rng rng(5);
  const StateArray x = RandomState(rng);
  double d[kTangentSize];
  for (double& v : d) v = 0.1 * rng.Normal();
  StateArray y, back;
  m.Plus(x.data(), d, y.data());
  m.Minus(y.data(), x.data(), back.data());
  for (int k = 0; k < kTangentSize; ++k) EXPECT_NEAR(back[k], d[k], 1e-12);
  Eigen::Matrix<double, kStateSize, kTangentSize, Eigen::RowMajor> P;
  Eigen::Matrix<double, kTangentSize, kStateSize, Eigen::RowMajor> M;
  m.PlusJacobian(x.data(), P.data());
  m.MinusJacobian(x.data(), M.data());
  EXPECT_LT((M * P - Mat15::Identity()).norm(), 1e-12);
}

}  // namespace
}  // namespace waco::estimation
