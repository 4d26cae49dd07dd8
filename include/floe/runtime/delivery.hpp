// Lockstep delivery: every data message a participant needs in a tick is
// received, or sent again, before that tick is processed, so that a lossy
// bus gives the same payloads as a clean one, only later.
//
// The protocol (the clock drivers run it; Process keeps the two ledgers):
//   1. Announce. Each node records what it publishes while it processes a
//      tick (PublicationLedger). A participant announces its batch in its
//      tick_done_t; the master forwards every participant's announcement,
//      with its own batch for the next tick, in that next tick_t. A batch is
//      filed under its announcement seq: the seq of the tick_t that carries
//      it (a participant's tick k output is announced by tick k+1, the
//      master's tick k output by tick k itself).
//   2. Count. A receiver files every data message it takes off the bus in
//      the window of the announcement it belongs to (ReceiptTracker). LCM
//      keeps each sender's order, and a tick's data is published before the
//      answer that releases the next tick, so window n is what arrived after
//      tick n-1 was first seen and before tick n was: exactly tick n's
//      manifest when nothing is lost.
//   3. Check and re-request. Before it processes tick n (the master: before
//      it runs the tick after the answers announced them) a receiver checks
//      window n against the manifest, channel by channel, for the channels
//      it subscribes to. A channel short of messages is asked for again
//      (resend_request_t); every publisher of it answers with its announced
//      messages (resend_t, the original bytes). The receiver drops what it
//      had of that channel in that window and delivers the complete set in
//      publication order (publisher name, then index): the same messages in
//      the same order as a clean run's.
//   4. A window with more messages than announced (a tick_t lost on the way,
//      so that data was counted one window early) passes its last extra
//      arrivals on to the next window, where they belong.
//
// A node's own publications are not checked (no floe process subscribes to
// a channel it publishes). FLOE_STATUS is not announced: its heartbeats are
// timed by the wall clock.
//
// Both classes are plain bookkeeping with no bus, unit-tested on their own
// (delivery_test.cpp).
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace floe::runtime {

// One line of a manifest: `count` messages on `channel` from `publisher`.
struct Announcement {
  std::string publisher;
  std::string channel;
  std::int32_t count = 0;
  bool operator==(const Announcement& o) const {
    return publisher == o.publisher && channel == o.channel && count == o.count;
  }
};

// What a node published, batch by batch, kept for a few batches so that it
// can send any of them again.
class PublicationLedger {
 public:
  // How many closed batches are kept for resending: a participant asks
  // within its tick, the recording (which never holds the run up) may ask
  // while the run goes on, and on a loaded machine its thread can fall
  // seconds behind the run: 8192 batches are ~10 s of wall time at the paper
  // mission's lockstep pace (more when the run itself slows down), at a cost
  // of a few MB per process (most batches are a few hundred bytes or empty).
  static constexpr std::size_t kKeptBatches = 8192;

  // A message as published (its encoded bytes) on `channel`, in the open batch.
  void record(const std::string& channel, const std::uint8_t* data, std::size_t size);
  // Closes the open batch under announcement seq `seq` and returns its
  // counts per channel (sorted by channel name) as announcements by `publisher`.
  std::vector<Announcement> close(std::int64_t seq, const std::string& publisher);
  // The messages of batch `seq` on `channel`, in publication order (null when
  // unknown or no longer kept).
  const std::vector<std::vector<std::uint8_t>>* find(std::int64_t seq, const std::string& channel) const;

 private:
  using Batch = std::map<std::string, std::vector<std::vector<std::uint8_t>>>;
  Batch open_;
  std::map<std::int64_t, Batch> closed_;
};

// What a node received, window by window, checked against manifests.
class ReceiptTracker {
 public:
  // The node subscribes to `channel` (only those are checked).
  void subscribe(const std::string& channel) { subscribed_.insert(channel); }
  // A tick with announcement seq `seq` was seen (first or again): data
  // arriving from now on belongs to window seq+1 at the earliest.
  void tick_seen(std::int64_t seq);
  // A data message on `channel` taken off the bus, known by the caller as
  // `arrival` (unique, increasing). Filed in the current window.
  void arrive(const std::string& channel, std::uint64_t arrival);

  // The outcome of checking one window against its manifest.
  struct Check {
    std::vector<std::string> incomplete;  // channels still short (sorted)
    std::vector<std::string> newly_incomplete;  // of those, found short by this call (to request at once)
  };
  // Checks window `seq` against `manifest` (announcements by `self` are
  // skipped). May be called repeatedly while resends come in.
  Check check(std::int64_t seq, const std::vector<Announcement>& manifest, const std::string& self);

  // A resent message (resend_t). Returns true when it was wanted.
  bool accept_resend(std::int64_t seq, const std::string& publisher, const std::string& channel, std::int32_t index,
                     std::int32_t count, std::vector<std::uint8_t> data);

  // A channel whose window is complete again from resends: drop the
  // `discard` arrivals, deliver `messages` in this order.
  struct Replacement {
    std::string channel;
    std::vector<std::uint64_t> discard;
    std::vector<std::vector<std::uint8_t>> messages;
  };
  // Takes the replacements completed since the last call.
  std::vector<Replacement> take_replacements();

  // Forgets windows up to and including `seq` (after they were delivered).
  void forget_through(std::int64_t seq);

  std::int64_t current_window() const { return window_; }
  std::int64_t messages_resent() const { return resent_; }
  std::int64_t windows_repaired() const { return repaired_; }

 private:
  struct Awaited {  // a channel of a window being replaced by resends
    std::vector<std::uint64_t> discard;
    std::map<std::string, std::vector<std::vector<std::uint8_t>>> slots;  // publisher -> by index
    std::map<std::string, std::vector<bool>> filled;
    std::int32_t missing = 0;
  };
  std::set<std::string> subscribed_;
  std::int64_t window_ = 0;  // where arrivals go: the seq of the next announcing tick
  std::map<std::int64_t, std::map<std::string, std::vector<std::uint64_t>>> arrivals_;  // window -> channel -> ids
  std::map<std::int64_t, std::set<std::string>> verified_;                              // window -> channels ok
  std::map<std::int64_t, std::map<std::string, Awaited>> awaited_;
  std::set<std::uint64_t> forwarded_;  // arrivals passed on to the next window once
  std::vector<Replacement> ready_;
  std::int64_t resent_ = 0;
  std::int64_t repaired_ = 0;
};

}  // namespace floe::runtime
