#pragma once
// Headless run of one scenario in deterministic lockstep: builds the as-built
// world and the simulated robot, plays the scenario's driver through the
// recording hal decorator, samples ground truth, renders pictures, and writes
// DIR/results.json (atomically) plus DIR/log/ and DIR/*.png.

#include <nlohmann/json.hpp>
#include <string>

#include "waco/runner/scenario.hpp"

namespace waco::runner {

struct RunOptions {
  std::string out_dir;
  bool render = true;            // AND-ed with the scenario's render.enabled
  bool progress = true;          // log progress lines for long runs
};

// Returns the results JSON it wrote. Throws std::runtime_error on I/O failures;
// a simulation fault (MuJoCo divergence) ends the run early and is reported in
// the results ("status": "sim_error").
nlohmann::json RunScenario(const Scenario& scenario, const RunOptions& options);

// Build identification for results files.
nlohmann::json BuildInfo();

}  // namespace waco::runner
