#include "floe/runtime/delivery.hpp"

#include <algorithm>

namespace floe::runtime {

// ---- PublicationLedger ---------------------------------------------------------

void PublicationLedger::record(const std::string& channel, const std::uint8_t* data, std::size_t size) {
  open_[channel].emplace_back(data, data + size);
}

std::vector<Announcement> PublicationLedger::close(std::int64_t seq, const std::string& publisher) {
  std::vector<Announcement> out;
  for (const auto& [channel, messages] : open_)
    out.push_back(Announcement{publisher, channel, static_cast<std::int32_t>(messages.size())});
  closed_[seq] = std::move(open_);
  open_.clear();
  while (closed_.size() > kKeptBatches) closed_.erase(closed_.begin());
  return out;
}

const std::vector<std::vector<std::uint8_t>>* PublicationLedger::find(std::int64_t seq,
                                                                      const std::string& channel) const {
  const auto b = closed_.find(seq);
  if (b == closed_.end()) return nullptr;
  const auto c = b->second.find(channel);
  return c == b->second.end() ? nullptr : &c->second;
}

// ---- ReceiptTracker ------------------------------------------------------------

void ReceiptTracker::tick_seen(std::int64_t seq) { window_ = std::max(window_, seq + 1); }

void ReceiptTracker::arrive(const std::string& channel, std::uint64_t arrival) {
  if (!subscribed_.count(channel)) return;
  arrivals_[window_][channel].push_back(arrival);
}

ReceiptTracker::Check ReceiptTracker::check(std::int64_t seq, const std::vector<Announcement>& manifest,
                                            const std::string& self) {
  Check out;
  std::map<std::string, std::map<std::string, std::int32_t>> expected;  // channel -> publisher -> count
  for (const auto& a : manifest)
    if (a.publisher != self && subscribed_.count(a.channel) && a.count > 0) expected[a.channel][a.publisher] += a.count;
  auto& verified = verified_[seq];
  auto& arrived = arrivals_[seq];
  auto& awaited = awaited_[seq];
  for (const auto& channel : subscribed_) {
    if (verified.count(channel)) continue;
    if (auto w = awaited.find(channel); w != awaited.end()) {
      if (w->second.missing > 0) out.incomplete.push_back(channel);
      continue;
    }
    std::int32_t need = 0;
    const auto e = expected.find(channel);
    if (e != expected.end())
      for (const auto& [publisher, count] : e->second) need += count;
    std::vector<std::uint64_t>& have = arrived[channel];
    if (static_cast<std::int64_t>(have.size()) >= need) {
      // Extra arrivals belong to the next window (a tick was seen late);
      // ones already passed on once are not announced anywhere: untracked.
      auto& next = arrivals_[seq + 1][channel];
      std::vector<std::uint64_t> extra(have.begin() + need, have.end());
      have.resize(static_cast<std::size_t>(need));
      std::vector<std::uint64_t> moved;
      for (const auto id : extra)
        if (!forwarded_.count(id)) {
          forwarded_.insert(id);
          moved.push_back(id);
        }
      next.insert(next.begin(), moved.begin(), moved.end());
      verified.insert(channel);
      continue;
    }
    Awaited a;
    a.discard = have;
    for (const auto& [publisher, count] : e->second) {
      a.slots[publisher].resize(static_cast<std::size_t>(count));
      a.filled[publisher].assign(static_cast<std::size_t>(count), false);
    }
    a.missing = need;
    awaited.emplace(channel, std::move(a));
    out.incomplete.push_back(channel);
    out.newly_incomplete.push_back(channel);
  }
  return out;
}

bool ReceiptTracker::accept_resend(std::int64_t seq, const std::string& publisher, const std::string& channel,
                                   std::int32_t index, std::int32_t count, std::vector<std::uint8_t> data) {
  const auto w = awaited_.find(seq);
  if (w == awaited_.end()) return false;
  const auto c = w->second.find(channel);
  if (c == w->second.end()) return false;
  Awaited& a = c->second;
  const auto slots = a.slots.find(publisher);
  if (slots == a.slots.end() || index < 0 || count != static_cast<std::int32_t>(slots->second.size()) ||
      index >= count)
    return false;
  auto filled = a.filled[publisher].begin() + index;
  if (*filled) return false;
  *filled = true;
  slots->second[static_cast<std::size_t>(index)] = std::move(data);
  ++resent_;
  if (--a.missing > 0) return true;
  Replacement r;
  r.channel = channel;
  r.discard = std::move(a.discard);
  for (auto& [p, messages] : a.slots)
    for (auto& m : messages) r.messages.push_back(std::move(m));
  ready_.push_back(std::move(r));
  ++repaired_;
  verified_[seq].insert(channel);
  w->second.erase(c);
  return true;
}

std::vector<ReceiptTracker::Replacement> ReceiptTracker::take_replacements() {
  std::vector<Replacement> out;
  out.swap(ready_);
  return out;
}

void ReceiptTracker::forget_through(std::int64_t seq) {
  const auto drop = [seq](auto& m) { m.erase(m.begin(), m.upper_bound(seq)); };
  for (const auto& [window, channels] : arrivals_) {
    if (window > seq) break;
    for (const auto& [channel, ids] : channels)
      for (const auto id : ids) forwarded_.erase(id);
  }
  drop(arrivals_);
  drop(verified_);
  drop(awaited_);
}

}  // namespace floe::runtime
