// Shared fixture of the tests that run the `floe` tool end to end: a fresh
// temporary folder per test, the tool's path, and a run that captures the
// exit code, stdout and stderr. Skips when the tool is not built.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace floe::test {

struct CliResult {
  int code;
  std::string out, err;
};

class CliFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = "/tmp/floe_cli_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    if (!std::ifstream(bin())) GTEST_SKIP() << bin() << " is not built";
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }

  static std::string bin() { return std::string(FLOE_BIN_DIR) + "/floe"; }
  // Writes dir_/name; returns its path.
  std::string write(const std::string& name, const std::string& text) const {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }
  static std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  // `floe ARGUMENTS` through the shell.
  CliResult run(const std::string& arguments) const {
    const std::string out = dir_ + "/stdout", err = dir_ + "/stderr";
    const int status = std::system((bin() + " " + arguments + " >" + out + " 2>" + err).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
  }
  std::string dir_;
};

}  // namespace floe::test
