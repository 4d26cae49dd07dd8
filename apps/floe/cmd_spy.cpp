// floe spy: lcm-spy on the machine's JDK with the floe types.
//
// Debian's lcm-spy script passes -Xincgc, which JDK 17 rejects; this starts
// lcm.spy.Spy directly with lcm.jar, jchart2d.jar and the floe message jar on
// the classpath and the run's LCM URL.
#include <unistd.h>

#include <cstdlib>
#include <iostream>

#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/core/config.hpp"
#include "floe/runtime/run_config.hpp"

namespace {

std::string jar(const char* env, const char* built) {
  const char* v = std::getenv(env);
  return v && *v ? v : built;
}

int run_spy(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe spy [CONFIG.yaml] [--lcm-url URL] [--dump SECONDS] [--list-types] [--print-command]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "Starts lcm-spy (lcm.spy.Spy) with the floe message types, on the LCM URL of CONFIG.yaml\n"
              << "(or --lcm-url, or LCM's default). --dump SECONDS runs it that long, prints the channel\n"
              << "table (channel, type, counts, ...) on stdout and exits; it needs a display (Xvfb works).\n"
              << "--list-types prints the LCM types lcm-spy finds on its classpath (no display needed).\n"
              << "Jars: FLOE_MSGS_JAR, LCM_JAR, JCHART2D_JAR override the built-in paths.\n";
    return 0;
  }
  auto url = args.option("--lcm-url");
  const auto dump = args.option("--dump");
  const bool print = args.flag("--print-command");
  const bool list_types = args.flag("--list-types");
  const auto files = args.positionals(0, 1);
  if (!files.empty() && !url) {
    auto doc = floe::core::ConfigDocument::load_file(files[0]);
    url = floe::runtime::load_run_config(doc).lcm_url;
  }
  std::string classpath = jar("LCM_JAR", FLOE_LCM_JAR) + ":" + jar("JCHART2D_JAR", FLOE_JCHART2D_JAR) + ":" +
                          jar("FLOE_MSGS_JAR", FLOE_MSGS_JAR);
  std::vector<std::string> cmd{FLOE_JAVA, "-Djava.net.preferIPv4Stack=true", "-Xmx256m"};
  if (list_types) {
    classpath += std::string(":") + FLOE_TOOLS_JAR;
    cmd.insert(cmd.end(), {"-cp", classpath, "floe.tools.ListTypes"});
    url.reset();
  } else if (dump) {
    double seconds = 0;
    try {
      seconds = std::stod(*dump);
    } catch (const std::exception&) {
      throw floe::core::UsageError("--dump: expected seconds, got '" + *dump + "'");
    }
    if (!(seconds > 0)) throw floe::core::UsageError("--dump: expected seconds > 0, got '" + *dump + "'");
    classpath += std::string(":") + FLOE_TOOLS_JAR;
    cmd.insert(cmd.end(), {"-cp", classpath, "floe.tools.SpyDump", *dump});
  } else {
    cmd.insert(cmd.end(), {"-cp", classpath, "lcm.spy.Spy"});
  }
  if (url) cmd.push_back("--lcm-url=" + *url);
  if (print) {
    for (std::size_t i = 0; i < cmd.size(); ++i) std::cout << (i ? " " : "") << cmd[i];
    std::cout << "\n";
    return 0;
  }
  std::vector<char*> c;
  for (auto& s : cmd) c.push_back(s.data());
  c.push_back(nullptr);
  execv(c[0], c.data());
  std::cerr << "floe spy: cannot start " << cmd[0] << "\n";
  return 1;
}

}  // namespace

FLOE_COMMAND("spy", "lcm-spy with the floe message types (works on JDK 17)", run_spy);
