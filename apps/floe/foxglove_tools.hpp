// The Foxglove tools of the floe CLI: the Python programs of
// scripts/floe_foxglove run with the project virtual environment's
// interpreter (.venv, made by scripts/setup).
#pragma once

#include <string>
#include <vector>

namespace floe::app {

// Throws floe::core::UsageError (exit 2, one line) when the project virtual
// environment is missing: "<what>: ... run scripts/setup".
void require_foxglove_venv(const std::string& what);

// Runs scripts/floe_foxglove/<script> with the venv's interpreter and `args`
// (the generated-types directory of the build is passed as --gen-dir);
// returns its exit code (127 when it cannot start).
int run_foxglove_tool(const std::string& script, const std::vector<std::string>& args);

// floe export --mcap: RUN_DIR/run.lcmlog -> out (default RUN_DIR/run.mcap); the exit code.
int export_mcap(const std::string& run_dir, const std::string& out);

}  // namespace floe::app
