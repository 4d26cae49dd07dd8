#include "run_report.hpp"

#include <iostream>

#include "floe/report/run_products.hpp"

namespace floe::app {

void finish_run_folder(const std::string& dir, bool figures) {
  floe::report::write_run_products(dir);
  (void)figures;
}

}  // namespace floe::app
