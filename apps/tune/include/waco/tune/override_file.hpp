#pragma once
// Override files: the tuned values as a flat YAML mapping from a dotted scenario
// key (as `waco run --set` takes it) to its value,
//
//   stack.mpc.terms.ee_terminal.weight: 12.5
//   "stack.mpc.terms.input.weights[2]": 0.8
//
// which `waco run SCENARIO --set-file FILE` applies before any --set
// (docs/tuning.md). `waco tune` writes DIR/best.override.yaml in this form.

#include <string>
#include <utility>
#include <vector>

namespace waco::tune {

// "key=value" per entry, in file order. Throws common::ConfigError naming the
// file, line and key when the file is not such a mapping.
std::vector<std::string> ReadOverrideFile(const std::string& path);

// Writes `values` (key, value) atomically, after `comment` lines (each prefixed "# ").
void WriteOverrideFile(const std::string& path, const std::vector<std::string>& comment,
                       const std::vector<std::pair<std::string, double>>& values);

}  // namespace waco::tune
