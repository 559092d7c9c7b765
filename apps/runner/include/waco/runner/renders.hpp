#pragma once
// Off-screen pictures of a run (OSMesa, see render/): named PNGs in the run
// directory, their wall time counted apart from the simulation's, and failures
// recorded instead of ending the run (a picture is never worth a lost result).

#include <spdlog/spdlog.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "waco/render/offscreen.hpp"
#include "waco/runner/scenario.hpp"
#include "waco/sim/sim_robot.hpp"
#include "waco/runner/truth_view.hpp"

namespace waco::runner {

class Renders {
 public:
  Renders(const Scenario& s, const TruthView& sim, const std::string& dir, bool enabled)
      : s_(s), sim_(sim), dir_(dir), enabled_(enabled && s.render.enabled) {}

  void Shot(const std::string& name, const render::CameraView& view, const std::vector<render::Decoration>& extra = {}) {
    if (!enabled_) return;
    const auto t0 = std::chrono::steady_clock::now();
    struct AddTime {
      std::chrono::steady_clock::time_point t0;
      double& total;
      ~AddTime() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
    } add{t0, seconds_};
    try {
      const sim::Physics* physics = sim_.physics();
      if (!physics) throw std::runtime_error("no physics to render from in this run");
      if (!renderer_)
        renderer_ = std::make_unique<render::OffscreenRenderer>(physics->model(), s_.render.width, s_.render.height);
      render::Image img = renderer_->Render(physics->data(), view, extra);
      render::WritePng(img, dir_ + "/" + name + ".png");
      written_.push_back(name + ".png");
    } catch (const std::exception& e) {
      errors_.push_back(name + ": " + e.what());
      spdlog::error("render {}: {}", name, e.what());
    }
  }
  // Every dot placed so far, as small blue spheres.
  std::vector<render::Decoration> DotDecorations() const {
    std::vector<render::Decoration> out;
    for (const auto& d : sim_.dots()) {
      render::Decoration dec;
      dec.shape = render::Decoration::Shape::kSphere;
      dec.position_m = d.p_building_m;
      dec.size_m = Eigen::Vector3d::Constant(0.004);
      dec.rgba = Eigen::Vector4f(0.05f, 0.1f, 0.9f, 1.f);
      out.push_back(dec);
    }
    return out;
  }
  // The tool from behind and beside, close.
  void ToolCloseup(const std::string& name) {
    const sim::GroundTruth g = sim_.Truth();
    render::CameraView v;
    v.lookat = g.T_building_marker_tip.translation();
    v.distance_m = 0.9;
    // Look from the side of the tool, slightly from above.
    const Eigen::Vector3d axis = g.T_building_ee.linear().col(2);
    v.azimuth_rad = std::atan2(axis.y(), axis.x()) + 0.9;   // from behind and beside the tool
    v.elevation_rad = -0.3;
    Shot(name, v, DotDecorations());
  }
  // The end of a run: "overview" (for a site with storeys above the working
  // one, a plan view with them cut away; else the site from above at an
  // angle) and "robot" (from behind and beside it, kept in view: renders.cpp).
  void EndPictures(const sim::GroundTruth& g);
  // Height (m) above which the static world is cut away: the working storey's
  // band top when something of the site lies above it, else +inf.
  double CutAboveZ() const;
  // `v` with the cut, and moved (azimuth, then distance) so that no wall
  // stands between its look-at point and the camera.
  render::CameraView KeepInView(render::CameraView v) const;
  const std::vector<std::string>& written() const { return written_; }
  double seconds() const { return seconds_; }
  const std::vector<std::string>& errors() const { return errors_; }

 private:
  const Scenario& s_;
  const TruthView& sim_;
  std::string dir_;
  bool enabled_;
  std::unique_ptr<render::OffscreenRenderer> renderer_;
  std::vector<std::string> written_, errors_;
  double seconds_ = 0.0;
};

}  // namespace waco::runner
