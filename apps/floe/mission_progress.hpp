// The mission's part of `floe launch`'s progress line: samples taken and the
// latest Chla value, the latest LTP and STP solve times, clearance warnings
// and collisions so far (from the run's own channels).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "floe/runtime/channels.hpp"
#include "floe/runtime/launcher.hpp"

namespace floe::app {

class MissionProgress : public floe::runtime::ProgressObserver {
 public:
  void attach(lcm::LCM& bus) override {
    namespace ch = floe::runtime::channels;
    bus.subscribe(ch::kChlaSample.name, &MissionProgress::on_sample, this)->setQueueCapacity(0);
    bus.subscribe(ch::kLtpPlan.name, &MissionProgress::on_plan, this);  // the latest is enough
    bus.subscribe(ch::kStpPlan.name, &MissionProgress::on_plan, this);
    bus.subscribe(ch::kMissionEvent.name, &MissionProgress::on_event, this)->setQueueCapacity(0);
  }

  std::string progress_text() const override {
    char buf[192];
    std::string out;
    if (samples_ > 0) {
      std::snprintf(buf, sizeof buf, "  samples %lld  chla %.3f", static_cast<long long>(samples_), last_chla_);
      out += buf;
    }
    if (!std::isnan(last_ltp_s_)) {
      std::snprintf(buf, sizeof buf, "  ltp %.1f ms", last_ltp_s_ * 1e3);
      out += buf;
    }
    if (!std::isnan(last_stp_s_)) {
      std::snprintf(buf, sizeof buf, "  stp %.2f ms", last_stp_s_ * 1e3);
      out += buf;
    }
    if (collisions_ || warnings_) {
      std::snprintf(buf, sizeof buf, "  warnings %lld  collisions %lld", static_cast<long long>(warnings_),
                    static_cast<long long>(collisions_));
      out += buf;
    }
    return out;
  }

 private:
  void on_sample(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::chla_sample_t* s) {
    ++samples_;
    last_chla_ = s->value;
  }
  void on_plan(const lcm::ReceiveBuffer*, const std::string& channel, const floe_msgs::plan_t* p) {
    (channel == floe::runtime::channels::kLtpPlan.name ? last_ltp_s_ : last_stp_s_) = p->solve_time_s;
  }
  void on_event(const lcm::ReceiveBuffer*, const std::string&, const floe_msgs::mission_event_t* e) {
    using E = floe_msgs::mission_event_t;
    if (e->kind == E::COLLISION_ICE || e->kind == E::COLLISION_RIDGE) ++collisions_;
    if (e->kind == E::CLEARANCE_WARNING) ++warnings_;
  }

  long long samples_ = 0;
  double last_chla_ = NAN;
  double last_ltp_s_ = NAN, last_stp_s_ = NAN;
  long long collisions_ = 0, warnings_ = 0;
};

}  // namespace floe::app
