#include "floe/vehicle/replay.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace floe::vehicle {

std::vector<ReplayRow> replay(const Remus100& model, const IntegratorOptions& options, const VehicleState& initial,
                              const std::vector<InputRow>& inputs) {
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (!std::isfinite(inputs[i].t))
      throw std::invalid_argument("replay: input row " + std::to_string(i) + ": time is not finite");
    if (i > 0 && !(inputs[i].t > inputs[i - 1].t))
      throw std::invalid_argument("replay: input row " + std::to_string(i) + ": time " +
                                  std::to_string(inputs[i].t) + " s does not increase");
  }
  std::vector<ReplayRow> out;
  if (inputs.empty()) return out;
  out.reserve(inputs.size());
  VehicleIntegrator integrator(model, options, initial, inputs.front().t);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    integrator.advance_to(inputs[i].t);
    out.push_back({inputs[i].t, integrator.state()});
    integrator.set_command({inputs[i].rudder_rad, inputs[i].stern_rad, inputs[i].rpm});
  }
  return out;
}

}  // namespace floe::vehicle
