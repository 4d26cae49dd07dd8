// What `floe launch` does with a run folder after the run (also after an
// abort): summary.json from the log, then the figures (floe report).
#pragma once

#include <string>

namespace floe::app {

// Writes DIR/summary.json; when `figures`, also runs the report.
void finish_run_folder(const std::string& dir, bool figures);

}  // namespace floe::app
