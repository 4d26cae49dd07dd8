// Input age limits: how old an input may be before its consumer stops using it.
//
// Every consumer of a periodic input (the reference in floe-control, the
// actuator command in floe-sim, the plan and the GP model in the planners,
// the vehicle state and the ice altitude everywhere) keeps one InputAge per
// input. It is stamped on receipt with the message's OWN time stamp (its
// utime, mission time, never the time of arrival) and queried at the
// consumer's mission time t:
//
//   age(t)        = t − last_stamp                    (0 when the stamp is ahead of t)
//   fresh         ⇔ a stamp has been received and age(t) ≤ max_age
//   stale_since   = last_stamp + max_age              (received at least once)
//                 = start + grace                     (never received)
//   stale_for(t)  = t − stale_since  (> 0 when stale)
//
// States: `waiting` (nothing received yet and t ≤ start + grace: the producer
// has not started, not a fault), `fresh`, `stale` (received before but older
// than max_age, or never received after the grace). Stamps that are not finite
// are refused (stamp() returns false and changes nothing); an older stamp than
// the newest seen (a reordered or replayed message) is kept out as well, so
// the age never goes backwards through reordering; and, when the consumer
// passes its own time at receipt, a stamp more than max_age ahead of it (a
// corrupt time stamp, which would otherwise make every later message look
// old and be refused).
//
// Default limits (default_max_age): for a producer of rate f (period T = 1/f)
//
//   max_age = max(3 T, T + 0.5 s)
//
// Why: 3 T lets two consecutive messages be lost (at 10 % independent loss a
// spurious timeout needs three in a row, probability 1e-3 per message) and
// still reacts within three periods to a dead producer; the T + 0.5 s floor
// covers scheduling jitter of fast producers in realtime, where three periods
// of a 20 Hz producer (0.15 s of mission time, 38 ms of wall time at
// time_warp 4) is within one scheduler delay on a loaded machine; 0.5 s of
// mission time is 0.125 s of wall time at time_warp 4. Examples: 20 Hz
// (control, navigation) 0.55 s; 5 Hz (STP reference, GP) 0.7 s; 1 Hz (DVL
// ice altitude, ridge detections) 3 s; 0.5 Hz (LTP plan) 6 s. A consumer may
// configure a longer limit where using an older input is still safe.
//
// Pure and clock free: mission times come in as arguments (s).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace floe::core {

// max(3 / rate, 1 / rate + 0.5) seconds; std::invalid_argument unless rate > 0 and finite.
inline double default_max_age(double producer_rate_hz) {
  if (!(producer_rate_hz > 0.0) || !std::isfinite(producer_rate_hz))
    throw std::invalid_argument("default_max_age: the producer rate must be > 0 Hz and finite");
  const double period = 1.0 / producer_rate_hz;
  return std::max(3.0 * period, period + 0.5);
}

class InputAge {
 public:
  enum class State { waiting, fresh, stale };

  struct Status {
    State state = State::waiting;
    double age_s = std::numeric_limits<double>::infinity();  // t − last stamp (s); +inf before any stamp
    double stale_since_s = 0.0;  // when the input became (or will become) stale (s)
    double stale_for_s = 0.0;    // t − stale_since when stale, else 0 (s)
    bool fresh() const { return state == State::fresh; }
    bool stale() const { return state == State::stale; }
  };

  // A change of state seen by poll(): the input went stale or came back.
  struct Transition {
    State from = State::waiting;
    State to = State::waiting;
    double t_s = 0.0;            // the poll time at which the change was seen (s)
    double stale_since_s = 0.0;  // for to == stale: when it became stale (s)
    double stale_for_s = 0.0;    // for from == stale: how long it had been stale (s)
  };

  // max_age_s > 0 (s); grace_s >= 0: how long after start_s a never-received
  // input is `waiting` rather than `stale`. std::invalid_argument otherwise.
  InputAge(std::string name, double max_age_s, double start_s = 0.0, double grace_s = 0.0)
      : name_(std::move(name)), max_age_(max_age_s), start_(start_s), grace_(grace_s) {
    if (!(max_age_s > 0.0) || !std::isfinite(max_age_s))
      throw std::invalid_argument("InputAge " + name_ + ": max_age must be > 0 s and finite");
    if (!(grace_s >= 0.0) || !std::isfinite(grace_s) || !std::isfinite(start_s))
      throw std::invalid_argument("InputAge " + name_ + ": start and grace must be finite, grace >= 0");
  }

  // On receipt: the message's own time stamp (s) and, if known, the
  // consumer's mission time now (s). False (nothing changes) for a non-finite
  // stamp, one older than the newest already seen, or one more than max_age
  // ahead of now.
  bool stamp(double message_time_s, std::optional<double> now_s = std::nullopt) {
    if (!std::isfinite(message_time_s)) return false;
    if (last_ && message_time_s < *last_) return false;
    if (now_s && message_time_s > *now_s + max_age_) return false;
    last_ = message_time_s;
    return true;
  }

  Status at(double t_s) const {
    Status s;
    if (!last_) {
      s.stale_since_s = start_ + grace_;
      s.state = t_s > s.stale_since_s ? State::stale : State::waiting;
    } else {
      s.age_s = std::max(0.0, t_s - *last_);
      s.stale_since_s = *last_ + max_age_;
      s.state = s.age_s <= max_age_ ? State::fresh : State::stale;
    }
    if (s.state == State::stale) s.stale_for_s = t_s - s.stale_since_s;
    return s;
  }

  bool fresh(double t_s) const { return at(t_s).fresh(); }

  // As at(), and reports a change of state since the previous poll() (the
  // first poll compares with `waiting`), for the consumer's "input X stale
  // since ..." / "input X back after ..." messages.
  std::optional<Transition> poll(double t_s) {
    const Status s = at(t_s);
    if (s.state == polled_) return std::nullopt;
    Transition tr;
    tr.from = polled_;
    tr.to = s.state;
    tr.t_s = t_s;
    tr.stale_since_s = s.stale_since_s;
    if (polled_ == State::stale) tr.stale_for_s = t_s - polled_stale_since_;
    polled_ = s.state;
    polled_stale_since_ = s.stale_since_s;
    return tr;
  }

  const std::string& name() const { return name_; }
  double max_age() const { return max_age_; }
  bool received() const { return last_.has_value(); }
  std::optional<double> last_stamp() const { return last_; }

 private:
  std::string name_;
  double max_age_;
  double start_;
  double grace_;
  std::optional<double> last_;
  State polled_ = State::waiting;
  double polled_stale_since_ = 0.0;
};

inline const char* to_string(InputAge::State s) {
  switch (s) {
    case InputAge::State::waiting: return "waiting";
    case InputAge::State::fresh: return "fresh";
    case InputAge::State::stale: return "stale";
  }
  return "unknown";
}

}  // namespace floe::core
