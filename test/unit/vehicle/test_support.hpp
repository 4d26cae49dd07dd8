// Helpers shared by the vehicle tests: reference-data paths and loaders.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <sstream>

#include <fstream>
#include <string>
#include <vector>

#include "floe/core/angles.hpp"
#include "floe/core/csv.hpp"
#include "floe/vehicle/replay.hpp"

namespace floe::vehicle::test {

inline std::string reference_dir() { return std::string(FLOE_SHARED_DIR) + "/reference/remus100/"; }

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

// GTEST_SKIP must run in the test body, so this returns the reason (empty: present).
inline std::string missing_reference(const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (!file_exists(reference_dir() + n)) return "reference file absent: " + reference_dir() + n;
  return "";
}

inline std::vector<InputRow> load_inputs(const std::string& path) {
  const auto table = floe::core::read_numeric_csv(path, {"t", "rudder_deg", "stern_deg", "rpm"});
  std::vector<InputRow> rows;
  const auto c_t = table.column("t"), c_r = table.column("rudder_deg"), c_s = table.column("stern_deg"),
             c_n = table.column("rpm");
  for (const auto& r : table.rows)
    rows.push_back({r[c_t], floe::core::deg_to_rad(r[c_r]), floe::core::deg_to_rad(r[c_s]), r[c_n]});
  return rows;
}

// At rest at 10 m depth, actuators 0: the reference runs' initial state.
inline VehicleState reference_initial_state() {
  VehicleState x = VehicleState::Zero();
  x[kZ] = 10.0;
  return x;
}


struct RunResult {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs the real `floe` binary in a fresh temporary directory (removed after
// the test); skips when the binary is not built.
class FloeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/floe-vehicle-cli-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    floe_ = std::string(FLOE_BIN_DIR) + "/floe";
    if (!file_exists(floe_)) GTEST_SKIP() << "floe binary absent: " << floe_;
  }
  void TearDown() override {
    if (!dir_.empty()) std::system(("rm -rf '" + dir_ + "'").c_str());
  }
  RunResult run(const std::string& args) const {
    const std::string out = dir_ + "/stdout", err = dir_ + "/stderr";
    const int status = std::system(("'" + floe_ + "' " + args + " > '" + out + "' 2> '" + err + "'").c_str());
    RunResult r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
  }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  std::string dir_, floe_;
};

}  // namespace floe::vehicle::test
