// Lockstep delivery bookkeeping (runtime/delivery.hpp): the ledger that
// announces and resends, the tracker that finds what is missing and puts the
// announced set back in publication order.
#include <gtest/gtest.h>

#include "floe/runtime/delivery.hpp"

namespace floe::runtime {
namespace {

std::vector<std::uint8_t> bytes(std::uint8_t v) { return {v, static_cast<std::uint8_t>(v + 1)}; }

TEST(PublicationLedger, AnnouncesCountsPerChannelAndKeepsBatchesForResending) {
  PublicationLedger ledger;
  const auto a = bytes(1), b = bytes(5), c = bytes(9);
  ledger.record("VEHICLE_STATE", a.data(), a.size());
  ledger.record("ICE_ALTITUDE", b.data(), b.size());
  ledger.record("VEHICLE_STATE", c.data(), c.size());
  const auto announced = ledger.close(3, "sim");
  ASSERT_EQ(announced.size(), 2u);  // sorted by channel
  EXPECT_EQ(announced[0], (Announcement{"sim", "ICE_ALTITUDE", 1}));
  EXPECT_EQ(announced[1], (Announcement{"sim", "VEHICLE_STATE", 2}));
  const auto* kept = ledger.find(3, "VEHICLE_STATE");
  ASSERT_NE(kept, nullptr);
  ASSERT_EQ(kept->size(), 2u);
  EXPECT_EQ((*kept)[0], a);  // publication order
  EXPECT_EQ((*kept)[1], c);
  EXPECT_TRUE(ledger.close(4, "sim").empty());  // nothing published since
  EXPECT_EQ(ledger.find(3, "GP_MODEL"), nullptr);
  for (std::int64_t s = 5; s < 5 + static_cast<std::int64_t>(PublicationLedger::kKeptBatches); ++s) ledger.close(s, "sim");
  EXPECT_EQ(ledger.find(3, "VEHICLE_STATE"), nullptr);  // no longer kept
}

TEST(ReceiptTracker, ACompleteWindowPassesAndUnsubscribedChannelsAreIgnored) {
  ReceiptTracker t;
  t.subscribe("VEHICLE_STATE");
  t.tick_seen(0);  // window 1 from now on
  t.arrive("VEHICLE_STATE", 10);
  t.arrive("GP_MODEL", 11);  // not subscribed: not counted
  const std::vector<Announcement> manifest{{"sim", "VEHICLE_STATE", 1}, {"gp", "GP_MODEL", 4}};
  const auto c = t.check(1, manifest, "stp");
  EXPECT_TRUE(c.incomplete.empty());
  EXPECT_TRUE(t.take_replacements().empty());
}

TEST(ReceiptTracker, OwnAnnouncementsAreNotChecked) {
  ReceiptTracker t;
  t.subscribe("X");
  EXPECT_TRUE(t.check(1, {{"me", "X", 2}}, "me").incomplete.empty());
}

TEST(ReceiptTracker, AShortChannelIsReplacedByTheResentSetInPublicationOrder) {
  ReceiptTracker t;
  t.subscribe("GP_MODEL");
  t.tick_seen(4);
  t.arrive("GP_MODEL", 100);  // one of three arrived
  const std::vector<Announcement> manifest{{"gp", "GP_MODEL", 3}};
  auto c = t.check(5, manifest, "ltp");
  ASSERT_EQ(c.incomplete, std::vector<std::string>{"GP_MODEL"});
  EXPECT_EQ(c.newly_incomplete, std::vector<std::string>{"GP_MODEL"});
  // Asked again: still short, but not new.
  c = t.check(5, manifest, "ltp");
  EXPECT_EQ(c.incomplete.size(), 1u);
  EXPECT_TRUE(c.newly_incomplete.empty());
  // Resends arrive out of order, one twice, one for another tick.
  EXPECT_TRUE(t.accept_resend(5, "gp", "GP_MODEL", 2, 3, bytes(30)));
  EXPECT_FALSE(t.accept_resend(5, "gp", "GP_MODEL", 2, 3, bytes(30)));  // duplicate
  EXPECT_FALSE(t.accept_resend(6, "gp", "GP_MODEL", 0, 3, bytes(7)));   // not awaited
  EXPECT_FALSE(t.accept_resend(5, "sim", "GP_MODEL", 0, 3, bytes(7)));  // not its publisher
  EXPECT_FALSE(t.accept_resend(5, "gp", "GP_MODEL", 0, 2, bytes(7)));   // wrong count
  EXPECT_TRUE(t.accept_resend(5, "gp", "GP_MODEL", 0, 3, bytes(10)));
  EXPECT_TRUE(t.take_replacements().empty());  // one still missing
  EXPECT_TRUE(t.accept_resend(5, "gp", "GP_MODEL", 1, 3, bytes(20)));
  const auto r = t.take_replacements();
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].channel, "GP_MODEL");
  EXPECT_EQ(r[0].discard, std::vector<std::uint64_t>{100});  // what had arrived is dropped...
  ASSERT_EQ(r[0].messages.size(), 3u);                      // ...for the whole set, in order
  EXPECT_EQ(r[0].messages[0], bytes(10));
  EXPECT_EQ(r[0].messages[1], bytes(20));
  EXPECT_EQ(r[0].messages[2], bytes(30));
  EXPECT_TRUE(t.check(5, manifest, "ltp").incomplete.empty());
  EXPECT_EQ(t.messages_resent(), 3);
  EXPECT_EQ(t.windows_repaired(), 1);
}

TEST(ReceiptTracker, SeveralPublishersOfOneChannelAreOrderedByName) {
  ReceiptTracker t;
  t.subscribe("MISSION_EVENT");
  t.tick_seen(0);
  const std::vector<Announcement> manifest{{"stp", "MISSION_EVENT", 1}, {"gp", "MISSION_EVENT", 1}};
  ASSERT_EQ(t.check(1, manifest, "x").incomplete.size(), 1u);
  EXPECT_TRUE(t.accept_resend(1, "stp", "MISSION_EVENT", 0, 1, bytes(2)));
  EXPECT_TRUE(t.accept_resend(1, "gp", "MISSION_EVENT", 0, 1, bytes(1)));
  const auto r = t.take_replacements();
  ASSERT_EQ(r.size(), 1u);
  ASSERT_EQ(r[0].messages.size(), 2u);
  EXPECT_EQ(r[0].messages[0], bytes(1));  // gp before stp
}

TEST(ReceiptTracker, ArrivalsCountedAWindowEarlyMoveOnOnce) {
  // A tick was lost on the way: tick 1's data arrived while window 1 was
  // still open (announced by tick 2). Window 1 has more than announced; the
  // last extra arrival belongs to window 2.
  ReceiptTracker t;
  t.subscribe("S");
  t.tick_seen(0);
  t.arrive("S", 1);  // tick 0's (announced by tick 1)
  t.arrive("S", 2);  // tick 1's, early
  EXPECT_TRUE(t.check(1, {{"p", "S", 1}}, "me").incomplete.empty());
  t.tick_seen(1);
  EXPECT_TRUE(t.check(2, {{"p", "S", 1}}, "me").incomplete.empty());  // found in window 2
  // An arrival nobody announces is passed on once, then no longer tracked.
  t.tick_seen(2);
  t.arrive("S", 3);
  EXPECT_TRUE(t.check(3, {}, "me").incomplete.empty());
  t.tick_seen(3);
  EXPECT_FALSE(t.check(4, {{"p", "S", 2}}, "me").incomplete.empty());  // 1 of 2 (the unannounced one)
}

TEST(ReceiptTracker, ForgottenWindowsAreGone) {
  ReceiptTracker t;
  t.subscribe("S");
  t.tick_seen(0);
  ASSERT_FALSE(t.check(1, {{"p", "S", 1}}, "me").incomplete.empty());
  t.forget_through(1);
  EXPECT_FALSE(t.accept_resend(1, "p", "S", 0, 1, bytes(1)));
}

}  // namespace
}  // namespace floe::runtime
