#include "waco/planning/obstacle_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace waco::planning {

ObstacleGrid::ObstacleGrid(double resolution_m, const Eigen::Vector2d& origin_m, int nx, int ny,
                           std::vector<std::uint8_t> occupied)
    : res_(resolution_m), origin_(origin_m), nx_(nx), ny_(ny), cells_(std::move(occupied)) {
  if (!(res_ > 0) || nx_ < 0 || ny_ < 0 || cells_.size() != static_cast<std::size_t>(nx_) * ny_)
    throw std::invalid_argument("ObstacleGrid: resolution must be positive and occupied must hold nx * ny cells");
}

Eigen::AlignedBox2d ObstacleGrid::Bounds() const {
  return Eigen::AlignedBox2d(origin_, origin_ + Eigen::Vector2d(nx_ * res_, ny_ * res_));
}

std::size_t ObstacleGrid::CountOccupied() const {
  return static_cast<std::size_t>(std::count_if(cells_.begin(), cells_.end(), [](std::uint8_t c) { return c != 0; }));
}

namespace {

constexpr double kFar = 1e20;   // "no obstacle" in the squared transform (finite keeps the algebra exact)

// 1-D squared Euclidean distance transform (Felzenszwalb & Huttenlocher, 2012)
// of f over n samples into d; v and z are scratch of n and n + 1.
void Edt1d(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = double(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

void ObstacleGrid::ComputeDistanceField() const {
  const std::size_t n = static_cast<std::size_t>(nx_) * ny_;
  distance_m_.assign(n, std::numeric_limits<float>::infinity());
  if (n == 0) return;
  const int m = std::max(nx_, ny_);
  std::vector<double> f(m), d(m), z(m + 1), tmp(n);
  std::vector<int> v(m);
  // Along y (columns), then along x (rows), on squared distances in cells.
  for (int ix = 0; ix < nx_; ++ix) {
    for (int iy = 0; iy < ny_; ++iy) f[iy] = cells_[static_cast<std::size_t>(iy) * nx_ + ix] ? 0.0 : kFar;
    Edt1d(f.data(), ny_, d.data(), v.data(), z.data());
    for (int iy = 0; iy < ny_; ++iy) tmp[static_cast<std::size_t>(iy) * nx_ + ix] = d[iy];
  }
  for (int iy = 0; iy < ny_; ++iy) {
    Edt1d(tmp.data() + static_cast<std::size_t>(iy) * nx_, nx_, d.data(), v.data(), z.data());
    for (int ix = 0; ix < nx_; ++ix)
      if (d[ix] < 0.5 * kFar)
        distance_m_[static_cast<std::size_t>(iy) * nx_ + ix] = static_cast<float>(std::sqrt(d[ix]) * res_);
  }
}

double ObstacleGrid::DistanceToObstacle(double x_m, double y_m) const {
  std::call_once(distance_once_, [this] { ComputeDistanceField(); });
  if (nx_ == 0 || ny_ == 0) return std::numeric_limits<double>::infinity();
  const int ix = CellX(x_m), iy = CellY(y_m);
  const int cx = std::clamp(ix, 0, nx_ - 1), cy = std::clamp(iy, 0, ny_ - 1);
  const double d = distance_m_[static_cast<std::size_t>(cy) * nx_ + cx];
  if (cx == ix && cy == iy) return d;
  // Outside the grid every obstacle o lies in the (convex) grid, so with q the
  // point's projection onto it |p - o|^2 >= |p - q|^2 + |q - o|^2.
  const Eigen::AlignedBox2d b = Bounds();
  const Eigen::Vector2d p(x_m, y_m);
  const Eigen::Vector2d q = p.cwiseMax(b.min()).cwiseMin(b.max());
  return std::sqrt((p - q).squaredNorm() + d * d);
}

FootprintChecker::FootprintChecker(std::shared_ptr<const ObstacleGrid> grid, const FootprintParams& footprint)
    : grid_(std::move(grid)), footprint_(footprint) {
  if (!grid_) throw std::invalid_argument("FootprintChecker: null grid");
  footprint_.Validate();
  corners_ = footprint_.Corners();
}

bool FootprintChecker::IsValid(const Pose2& T) const {
  const ObstacleGrid& g = *grid_;
  const double c = std::cos(T.yaw_rad), s = std::sin(T.yaw_rad);
  std::array<Eigen::Vector2d, 4> w;
  double ymin = 1e300, ymax = -1e300;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d& b = corners_[k];
    w[k] = Eigen::Vector2d(T.x_m + c * b.x() - s * b.y(), T.y_m + s * b.x() + c * b.y());
    ymin = std::min(ymin, w[k].y());
    ymax = std::max(ymax, w[k].y());
  }
  const double res = g.resolution_m();
  const double oy = g.origin_m().y();
  const int iy0 = std::max(0, g.CellY(ymin)), iy1 = std::min(g.ny() - 1, g.CellY(ymax));
  for (int iy = iy0; iy <= iy1; ++iy) {
    // x extent of the rectangle within this row's strip [ya, yb].
    const double ya = std::max(ymin, oy + iy * res), yb = std::min(ymax, oy + (iy + 1) * res);
    double xlo = 1e300, xhi = -1e300;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d& p = w[k];
      const Eigen::Vector2d& q = w[(k + 1) & 3];
      const double dy = q.y() - p.y();
      if (std::abs(dy) < 1e-12) {
        if (p.y() >= ya && p.y() <= yb) {
          xlo = std::min({xlo, p.x(), q.x()});
          xhi = std::max({xhi, p.x(), q.x()});
        }
        continue;
      }
      double t0 = (ya - p.y()) / dy, t1 = (yb - p.y()) / dy;
      if (t0 > t1) std::swap(t0, t1);
      t0 = std::max(t0, 0.0);
      t1 = std::min(t1, 1.0);
      if (t0 > t1) continue;
      const double xa = p.x() + t0 * (q.x() - p.x()), xb = p.x() + t1 * (q.x() - p.x());
      xlo = std::min({xlo, xa, xb});
      xhi = std::max({xhi, xa, xb});
    }
    if (xlo > xhi) continue;
    const int ix0 = std::max(0, g.CellX(xlo)), ix1 = std::min(g.nx() - 1, g.CellX(xhi));
    if (ix0 > ix1) continue;
    if (std::memchr(g.row(iy) + ix0, 1, static_cast<std::size_t>(ix1 - ix0 + 1)) != nullptr) return false;
  }
  return true;
}

double FootprintChecker::Clearance(const Pose2& T) const {
  if (!IsValid(T)) return 0.0;
  const double c = std::cos(T.yaw_rad), s = std::sin(T.yaw_rad);
  const double step = 0.5 * grid_->resolution_m();
  double best = std::numeric_limits<double>::infinity();
  // Outside an obstacle-free rectangle, the nearest obstacle is nearest to its
  // boundary: walk the perimeter.
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d a = corners_[k], b = corners_[(k + 1) & 3];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step)));
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / n);
      best = std::min(best, grid_->DistanceToObstacle(T.x_m + c * p.x() - s * p.y(), T.y_m + s * p.x() + c * p.y()));
    }
  }
  return best;
}

bool FootprintChecker::MotionValid(const Pose2& a, const Pose2& b, bool allow_reverse, double step_m) const {
  const TurnDriveTurn m = Decompose(a, b, allow_reverse);
  const double step_rad = step_m / footprint_.CircumscribedRadius();
  return ForEachPoseOnMotion(a, m, step_m, step_rad, [this](const Pose2& p) { return IsValid(p); });
}

}  // namespace waco::planning
