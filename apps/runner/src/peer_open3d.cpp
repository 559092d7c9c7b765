// Open3D's point-to-plane ICP as the peer of our ICP (built only with Open3D).
#include <open3d/Open3D.h>

#include "waco/runner/peer_icp.hpp"

namespace waco::runner {

namespace {

class Open3dIcp final : public PeerIcp {
 public:
  Open3dIcp(const std::vector<Eigen::Vector3f>& pts, const std::vector<Eigen::Vector3f>& normals) {
    target_.points_.reserve(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      target_.points_.push_back(pts[i].cast<double>());
      target_.normals_.push_back(normals[i].cast<double>());
    }
  }
  std::string name() const override { return "open3d"; }
  common::Rigidd Align(const std::vector<Eigen::Vector3f>& source, const common::Rigidd& guess, double max_dist,
                       int max_iterations) override {
    open3d::geometry::PointCloud src;
    src.points_.reserve(source.size());
    for (const auto& p : source) src.points_.push_back(p.cast<double>());
    Eigen::Matrix4d init = Eigen::Matrix4d::Identity();
    init.block<3, 3>(0, 0) = guess.R;
    init.block<3, 1>(0, 3) = guess.p;
    const auto result = open3d::pipelines::registration::RegistrationICP(
        src, target_, max_dist, init, open3d::pipelines::registration::TransformationEstimationPointToPlane(),
        open3d::pipelines::registration::ICPConvergenceCriteria(1e-6, 1e-6, max_iterations));
    common::Rigidd T;
    T.R = result.transformation_.block<3, 3>(0, 0);
    T.p = result.transformation_.block<3, 1>(0, 3);
    return T;
  }

 private:
  open3d::geometry::PointCloud target_;
};

}  // namespace

std::unique_ptr<PeerIcp> MakePeerIcp(const std::vector<Eigen::Vector3f>& pts, const std::vector<Eigen::Vector3f>& normals) {
  return std::make_unique<Open3dIcp>(pts, normals);
}

}  // namespace waco::runner
