#pragma once
// A well-known ICP implementation to compare ours with, built only when the peer
// library is installed (CMake option WACO_PEER_OPEN3D, on when Open3D is found),
// so that the main build stays lean.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "waco/common/geometry.hpp"

namespace waco::runner {

class PeerIcp {
 public:
  virtual ~PeerIcp() = default;
  virtual std::string name() const = 0;
  // Point-to-plane ICP of source points (sensor frame) onto the target map
  // (building frame, with normals) from the initial guess; max correspondence
  // distance in metres.
  virtual common::Rigidd Align(const std::vector<Eigen::Vector3f>& source, const common::Rigidd& guess,
                               double max_correspondence_m, int max_iterations) = 0;
};

// nullptr when no peer was built in.
std::unique_ptr<PeerIcp> MakePeerIcp(const std::vector<Eigen::Vector3f>& map_points,
                                     const std::vector<Eigen::Vector3f>& map_normals);

}  // namespace waco::runner
