// floe vehicle replay: open-loop replay of a command table through the
// REMUS-100 model integrated with CVODE (no LCM, no clock).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "floe/core/angles.hpp"
#include "floe/core/args.hpp"
#include "floe/core/config.hpp"
#include "floe/core/csv.hpp"
#include "floe/core/limits.hpp"
#include "floe/core/input_text.hpp"
#include "floe/vehicle/config.hpp"
#include "floe/vehicle/replay.hpp"

namespace floe::app {
int run_vehicle_envelope(const std::vector<std::string>& args);  // cmd_vehicle_envelope.cpp
}

namespace {

using floe::core::InputError;
using floe::core::UsageError;
using namespace floe::vehicle;

const char* const kVehicleUsage =
    "floe vehicle replay INPUTS.csv [options] | floe vehicle envelope [options]   (floe vehicle SUB --help for details)";
const char* const kReplayUsage =
    "floe vehicle replay INPUTS.csv [--config F.yaml] [--initial \"x,y,z,phi,theta,psi,u,v,w,p,q,r\"] "
    "[--out STATES.csv] [--rtol X] [--atol X]";
const char* const kReplayHelp =
    "\n"
    "Integrates the REMUS-100 model (CVODE) open loop through a table of commands.\n"
    "\n"
    "INPUTS.csv   header t,rudder_deg,stern_deg,rpm; each row's command (deg, deg, rpm) is held\n"
    "             from its t (s) until the next row's t; t must increase (by 1e-6 s at least)\n"
    "             within [0, 172800] s (two days), at most 1000000 rows. Commands beyond the actuator\n"
    "             limits (15 deg, 1525 rpm) are clamped to them; beyond 180 deg or 100000 rpm\n"
    "             they are refused as garbage.\n"
    "Output       CSV t,x,y,z,phi,theta,psi,u,v,w,p,q,r (s, m NED, rad, body m/s, rad/s; %.17g)\n"
    "             at every input row time: the state there before that row's command applies.\n"
    "--config F   read the 'vehicle' block of a run YAML (initial, integrator, current);\n"
    "             integrator.method: adams is ~2x faster than bdf here (non-stiff model).\n"
    "--initial S  initial motion state, 12 comma-separated SI values (m, rad, m/s, rad/s);\n"
    "             default: at rest at z = 10 m, level, actuators 0.\n"
    "--out F      write the CSV to F instead of stdout.\n"
    "--rtol X, --atol X   CVODE tolerances (default 1e-8 each, or the config's).\n";

VehicleState parse_initial(const std::string& text, VehicleState x) {
  std::vector<double> values;
  std::stringstream ss(text);
  for (std::string cell; std::getline(ss, cell, ',');) {
    const auto b = cell.find_first_not_of(" \t");
    const auto e = cell.find_last_not_of(" \t");
    double v = 0;
    if (b == std::string::npos || !floe::core::parse_decimal(cell.substr(b, e - b + 1), v, true))
      throw UsageError("--initial: expected 12 comma-separated finite numbers, got '" + floe::core::printable(text) + "'");
    values.push_back(v);
  }
  if (values.size() != 12)
    throw UsageError("--initial: expected 12 comma-separated finite numbers, got " + std::to_string(values.size()));
  namespace limits = floe::core::limits;
  const auto range = [&](int i, double limit, const std::string& what) {
    if (!(std::abs(values[static_cast<std::size_t>(i)]) <= limit)) {
      std::ostringstream got;
      got << values[static_cast<std::size_t>(i)];
      throw UsageError("--initial: expected " + what + ", got " + got.str());
    }
  };
  const std::string h = std::to_string(static_cast<long>(limits::kMaxHorizontal));
  range(0, limits::kMaxHorizontal, "|x| <= " + h + " m");
  range(1, limits::kMaxHorizontal, "|y| <= " + h + " m");
  range(2, limits::kMaxDepth, "|z| <= " + std::to_string(static_cast<long>(limits::kMaxDepth)) + " m");
  range(3, floe::core::kPi, "|phi| <= pi rad");
  if (!(std::abs(values[4]) < floe::core::kPi / 2))
    throw UsageError("--initial: expected |theta| < pi/2 rad, got " + std::to_string(values[4]));
  range(5, limits::kMaxHeading, "|psi| <= " + std::to_string(static_cast<long>(limits::kMaxHeading)) + " rad");
  for (int i = 6; i < 9; ++i) range(i, limits::kMaxSurge, "|u|, |v|, |w| <= 20 m/s");
  for (int i = 9; i < 12; ++i) range(i, limits::kMaxRate, "|p|, |q|, |r| <= 10 rad/s");
  for (int i = 0; i < 12; ++i) x[i] = values[static_cast<std::size_t>(i)];
  return x;
}

// Same ranges as the config keys vehicle.integrator.rtol / atol.
double tolerance(floe::core::Args& args, const std::string& name, double fallback, double hi, const char* range) {
  const double v = args.number(name, fallback);
  if (!(v >= 1e-14 && v <= hi)) {
    std::ostringstream got;
    got << v;
    throw UsageError(name + ": expected a number in " + range + ", got " + got.str());
  }
  return v;
}

std::vector<InputRow> read_inputs(const std::string& path) {
  const std::vector<std::string> columns{"t", "rudder_deg", "stern_deg", "rpm"};
  const floe::core::CsvTable table = floe::core::read_numeric_csv(path, columns);
  if (table.header != columns)
    throw InputError(path + ": header: expected exactly the columns t,rudder_deg,stern_deg,rpm, got " +
                     std::to_string(table.header.size()) + " columns");
  if (table.rows.empty()) throw InputError(path + ": expected at least one data row, got none");
  namespace limits = floe::core::limits;
  std::vector<InputRow> rows;
  rows.reserve(table.rows.size());
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const auto& r = table.rows[i];
    const auto out_of_range = [&](const char* column, const std::string& expected, double got) {
      std::ostringstream msg;
      msg.precision(17);
      msg << path << ":" << table.lines[i] << ": column '" << column << "': expected " << expected << ", got " << got;
      throw InputError(msg.str());
    };
    if (!(r[0] >= 0 && r[0] <= limits::kMaxReplayTime))
      out_of_range("t", "a time in [0, " + std::to_string(static_cast<long>(limits::kMaxReplayTime)) + "] s", r[0]);
    const std::string fin = "a command in [-" + std::to_string(static_cast<int>(limits::kMaxFinCommandDeg)) + ", " +
                            std::to_string(static_cast<int>(limits::kMaxFinCommandDeg)) + "] deg";
    if (!(std::abs(r[1]) <= limits::kMaxFinCommandDeg)) out_of_range("rudder_deg", fin, r[1]);
    if (!(std::abs(r[2]) <= limits::kMaxFinCommandDeg)) out_of_range("stern_deg", fin, r[2]);
    if (!(std::abs(r[3]) <= limits::kMaxRpmCommand))
      out_of_range("rpm", "a command in [-" + std::to_string(static_cast<long>(limits::kMaxRpmCommand)) + ", " +
                              std::to_string(static_cast<long>(limits::kMaxRpmCommand)) + "] rpm",
                   r[3]);
    if (i > 0 && !(r[0] >= rows.back().t + limits::kMinReplayStep)) {
      std::ostringstream msg;
      msg.precision(17);
      msg << path << ":" << table.lines[i] << ": column 't': expected a time at least " << limits::kMinReplayStep
          << " s after " << rows.back().t << " s (line " << table.lines[i - 1] << "), got " << r[0];
      throw InputError(msg.str());
    }
    rows.push_back({r[0], floe::core::deg_to_rad(r[1]), floe::core::deg_to_rad(r[2]), r[3]});
  }
  return rows;
}

void write_states(std::FILE* out, const std::vector<ReplayRow>& rows) {
  std::fputs("t,x,y,z,phi,theta,psi,u,v,w,p,q,r\n", out);
  for (const auto& row : rows) {
    std::fprintf(out, "%.17g", row.t);
    for (int i = 0; i < 12; ++i) std::fprintf(out, ",%.17g", row.state[i]);
    std::fputc('\n', out);
  }
}

int run_replay(const std::vector<std::string>& argv) {
  floe::core::Args args(argv, kReplayUsage);
  if (args.help_requested()) {
    std::cout << "usage: " << kReplayUsage << "\n" << kReplayHelp;
    return 0;
  }
  VehicleConfig config;
  if (const auto path = args.option("--config")) {
    const auto doc = floe::core::ConfigDocument::load_file(*path);
    load_vehicle_config(doc.reader().optional_section("vehicle"), config);
  }
  if (const auto initial = args.option("--initial")) config.initial = parse_initial(*initial, config.initial);
  const auto out_path = args.option("--out");
  config.integrator.rtol = tolerance(args, "--rtol", config.integrator.rtol, 1e-2, "[1e-14, 0.01]");
  config.integrator.atol = tolerance(args, "--atol", config.integrator.atol, 1.0, "[1e-14, 1]");
  const std::string inputs_path = args.positionals(1, 1).front();

  const std::vector<InputRow> inputs = read_inputs(inputs_path);
  const Remus100 model(config.params, config.current);
  const std::vector<ReplayRow> states = replay(model, config.integrator, config.initial, inputs);

  if (!out_path) {
    write_states(stdout, states);
    return std::fflush(stdout) == 0 ? 0 : 1;
  }
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(out_path->c_str(), "w"), &std::fclose);
  if (!file) throw InputError(*out_path + ": cannot write the file");
  write_states(file.get(), states);
  if (std::fflush(file.get()) != 0 || std::ferror(file.get())) throw InputError(*out_path + ": write failed");
  return 0;
}

int run_vehicle(const std::vector<std::string>& args) {
  if (args.empty()) throw UsageError("expected a subcommand (replay, envelope)\nusage: " + std::string(kVehicleUsage));
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << "usage: " << kVehicleUsage << "\n\nsubcommands:\n"
              << "  replay   open-loop replay of a command CSV through the REMUS-100 model (CVODE)\n"
              << "  envelope maneuvering envelope (open and closed loop) and the planner bounds it supports\n";
    return 0;
  }
  if (args[0] == "replay") return run_replay(std::vector<std::string>(args.begin() + 1, args.end()));
  if (args[0] == "envelope") return floe::app::run_vehicle_envelope(std::vector<std::string>(args.begin() + 1, args.end()));
  throw UsageError("unknown subcommand '" + args[0] + "'\nusage: " + std::string(kVehicleUsage));
}

}  // namespace

FLOE_COMMAND("vehicle", "REMUS-100 model tools: open-loop replay of a command CSV, maneuvering envelope", run_vehicle);
