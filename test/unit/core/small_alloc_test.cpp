// The small-block operator new/delete (src/core/small_alloc.cpp): blocks of
// every size keep their contents and 16-byte alignment, a block freed by
// another thread is reused safely, and caching really happens (a freed small
// block is handed out again to the same thread).
#include <gtest/gtest.h>

#include <malloc.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

bool aligned16(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 16 == 0; }

}  // namespace

TEST(SmallAlloc, SizesKeepContentsAndAlignment) {
  std::vector<std::unique_ptr<unsigned char[]>> blocks;
  std::vector<std::size_t> sizes;
  for (std::size_t size = 0; size <= 1100; size += (size < 600 ? 1 : 37)) {
    blocks.emplace_back(new unsigned char[size == 0 ? 1 : size]);
    sizes.push_back(size);
    ASSERT_TRUE(aligned16(blocks.back().get())) << size;
    std::memset(blocks.back().get(), static_cast<int>(size & 0xff), size);
  }
  for (std::size_t i = 0; i < blocks.size(); ++i)
    for (std::size_t k = 0; k < sizes[i]; ++k) ASSERT_EQ(blocks[i][k], static_cast<unsigned char>(sizes[i] & 0xff));
}

TEST(SmallAlloc, AFreedSmallBlockIsReusedByTheSameThread) {
  void* a = ::operator new(40);
  // The replacement is the one linked in: its header holds the size class (48 bytes: 3).
  std::size_t header = 0;
  std::memcpy(&header, reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(a) - 16), sizeof header);
  EXPECT_EQ(header, 3u);
  ::operator delete(a);
  void* b = ::operator new(33);  // same 48-byte class
  EXPECT_EQ(a, b);
  ::operator delete(b);
  void* big = ::operator new(4096);  // not cached: straight to malloc
  EXPECT_TRUE(aligned16(big));
  ::operator delete(big);
}

TEST(SmallAlloc, BlocksFreedOnOtherThreads) {
  constexpr int kThreads = 4, kBlocks = 5000;
  std::vector<std::vector<std::string*>> made(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&made, t] {
      for (int i = 0; i < kBlocks; ++i) made[static_cast<std::size_t>(t)].push_back(new std::string(static_cast<std::size_t>(i % 300), static_cast<char>('a' + t)));
    });
  for (auto& th : threads) th.join();
  threads.clear();
  // Each thread frees another thread's blocks, then allocates again from its cache.
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&made, t] {
      auto& theirs = made[static_cast<std::size_t>((t + 1) % kThreads)];
      for (std::size_t i = 0; i < theirs.size(); ++i) {
        ASSERT_EQ(theirs[i]->size(), i % 300);
        if (!theirs[i]->empty()) {
          ASSERT_EQ((*theirs[i])[0], static_cast<char>('a' + (t + 1) % kThreads));
        }
        delete theirs[i];
      }
      std::vector<std::unique_ptr<std::vector<int>>> again;
      for (int i = 0; i < kBlocks; ++i) again.emplace_back(new std::vector<int>(static_cast<std::size_t>(i % 100), i));
      for (int i = 0; i < kBlocks; ++i) ASSERT_EQ(again[static_cast<std::size_t>(i)]->size(), static_cast<std::size_t>(i % 100));
    });
  for (auto& th : threads) th.join();
}

// A thread that frees blocks but never allocates one (a helper handed
// another thread's work) returns its cache when it exits: glibc's count of
// bytes in use drops back by those blocks once it is joined.
TEST(SmallAlloc, AThreadThatOnlyFreesReturnsItsCacheAtExit) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer owns malloc (its leak checker covers this case)";
#endif
  constexpr int kBlocks = 400;
  constexpr std::size_t kSize = 200;  // class 13: 208 + 16 bytes of header each
  std::vector<void*> blocks;
  for (int i = 0; i < kBlocks; ++i) blocks.push_back(::operator new(kSize));
  const std::size_t before = mallinfo2().uordblks;
  std::thread freer([&blocks] {
    for (void* b : blocks) ::operator delete(b);
  });
  freer.join();
  const std::size_t after = mallinfo2().uordblks;
  // All of them were cached by the freer (400 < the 512-block cap) and must
  // be back with malloc now: at least 400 * 224 bytes fewer in use.
  EXPECT_LE(after + kBlocks * (kSize + 16) - 4096, before) << "before " << before << ", after " << after;
}
