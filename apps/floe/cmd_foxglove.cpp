// floe foxglove: the LCM bus of a run, live in Foxglove (the Foxglove SDK's
// WebSocket server on 127.0.0.1), with the mapping of floe export --mcap.
#include <signal.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "command.hpp"
#include "floe/core/args.hpp"
#include "floe/report/run_products.hpp"
#include "floe/core/config.hpp"
#include "floe/core/json.hpp"
#include "floe/runtime/run_config.hpp"
#include "floe/world/world.hpp"
#include "foxglove_tools.hpp"

namespace fs = std::filesystem;

namespace {

// The world of CONFIG.yaml as the bridge reads it from a run folder:
// summary.json's `world` and `samples.hotspot_level`, and ice.csv.
void write_world(const floe::core::ConfigDocument& doc, std::uint64_t seed, const fs::path& dir) {
  double hotspot_level = 1.0;
  if (doc.reader().has("report"))
    doc.section("report").optional("hotspot_level", hotspot_level, floe::core::Check<double>{});
  floe::core::JsonWriter w(true);
  w.begin_object();
  w.key("samples").begin_object().field("hotspot_level", hotspot_level).end_object();
  if (doc.reader().has("world")) {
    floe::world::WorldConfig cfg;
    floe::world::load_world_config(doc.section("world"), cfg);
    floe::world::build_world(cfg, floe::world::world_seed(seed)).ice.save_csv((dir / "ice.csv").string());
    floe::report::write_world_json(w, cfg);
  }
  w.end_object();
  std::ofstream((dir / "summary.json").string()) << w.str() << "\n";
}

int run_foxglove(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, "floe foxglove [CONFIG.yaml] [--set key.path=value ...] [--port 8765] [--status-every 30]");
  if (args.help_requested()) {
    std::cout << "usage: " << args.usage() << "\n\n"
              << "Serves the LCM bus of a running mission to Foxglove on ws://127.0.0.1:PORT (Foxglove:\n"
              << "Open connection -> Foxglove WebSocket), with the channels and the 3-D scene of\n"
              << "floe export --mcap. CONFIG.yaml (the one given to floe launch, with the same --set)\n"
              << "names the LCM URL and the world (ice, ridges, mission box); without it the default URL\n"
              << "and no world. --port 0 takes any free port. Runs until Ctrl-C. Start it next to the\n"
              << "launch (inside the same network namespace when the run uses one). The bridge runs\n"
              << "under SCHED_IDLE (niceness 19): it only gets a CPU the mission's processes leave idle.\n"
              << "When it falls behind, state-like channels show their latest message and events,\n"
              << "samples and process status their newest 1000; a status line every --status-every\n"
              << "seconds (0: only at the end) and at the end counts what was received, shown and\n"
              << "dropped, and the datagrams the kernel dropped on the bridge's socket.\n";
    return 0;
  }
  const auto sets = args.options("--set");
  const int port = args.integer("--port", 8765);
  if (port < 0 || port > 65535) throw floe::core::UsageError("--port: expected 0..65535, got " + std::to_string(port));
  const double status_every = args.number("--status-every", 30.0);
  std::ostringstream every;
  every << status_every;
  if (!(status_every >= 0.0)) throw floe::core::UsageError("--status-every: expected seconds >= 0, got " + every.str());
  const auto pos = args.positionals(0, 1);
  floe::app::require_foxglove_venv("the live bridge");
  std::string url = floe::runtime::RunConfig{}.lcm_url;
  std::vector<std::string> tool_args{"--port", std::to_string(port), "--status-every", every.str()};
  fs::path world_dir;
  if (!pos.empty()) {
    auto doc = floe::core::ConfigDocument::load_file(pos[0]);
    for (const auto& s : sets) doc.apply_override(s);
    const auto run = floe::runtime::load_run_config(doc);
    url = run.lcm_url;
    std::string tmpl = (fs::temp_directory_path() / "floe-foxglove.XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw floe::core::InputError("cannot create a temporary folder");
    world_dir = tmpl;
    try {
      write_world(doc, run.seed, world_dir);
    } catch (...) {
      fs::remove_all(world_dir);
      throw;
    }
    tool_args.insert(tool_args.end(), {"--world-dir", world_dir.string()});
  } else if (!sets.empty()) {
    throw floe::core::UsageError("--set needs CONFIG.yaml");
  }
  tool_args.insert(tool_args.end(), {"--lcm-url", url});
  // The bridge puts itself under SCHED_IDLE before it starts a thread
  // (bridge.py): a viewer must not make the vehicle miss its deadlines.
  const int rc = floe::app::run_foxglove_tool("bridge.py", tool_args);
  if (!world_dir.empty()) fs::remove_all(world_dir);
  return rc;
}

}  // namespace

FLOE_COMMAND("foxglove", "live view of a mission's LCM bus in Foxglove (WebSocket on 127.0.0.1)", run_foxglove);
