#pragma once
// The tuning report: one self-contained HTML page (inline CSS and SVG) from the
// evaluation store alone (store.hpp): the objective over evaluations with the
// best so far, each parameter's trace, the initial and best values, the
// before/after table per objective figure on the validation seeds, and every
// run with a hard failure.
//
// Threads: the calling thread.

#include <string>

#include "waco/tune/store.hpp"

namespace waco::tune {

// Renders the page from `store`; throws std::runtime_error naming the store
// when it holds no tuning (no meta "parameters" or no evaluation).
std::string RenderTuningReport(const Store& store);
// RenderTuningReport, written atomically to `path`.
void WriteTuningReport(const Store& store, const std::string& path);

}  // namespace waco::tune
