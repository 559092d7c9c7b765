#include "waco/runner/peer_icp.hpp"

namespace waco::runner {

std::unique_ptr<PeerIcp> MakePeerIcp(const std::vector<Eigen::Vector3f>&, const std::vector<Eigen::Vector3f>&) {
  return nullptr;
}

}  // namespace waco::runner
