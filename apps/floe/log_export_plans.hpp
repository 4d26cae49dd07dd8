// floe log export-plans (cmd_log_export_plans.cpp), registered by floe log.
#pragma once

#include <string>
#include <vector>

namespace floe::app {

// argv: the arguments after "export-plans".
int run_log_export_plans(const std::vector<std::string>& argv);

}  // namespace floe::app
