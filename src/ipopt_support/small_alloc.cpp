// Thread-caching replacement of the global operator new/delete for small
// blocks, linked into the executables that run the planners (floe_small_alloc).
//
// Why: Ipopt 3.11 allocates and frees its vectors and caches at every
// iteration, thousands of blocks of a few dozen bytes per solve, and frees
// them in bursts that overflow glibc's per-thread cache (7 blocks per size),
// so most frees take glibc's slower paths: ~10 % of the instructions of a
// small LTP solve (callgrind), ~6 % saved by this allocator.
//
// How: blocks of up to 512 bytes are rounded up to 16-byte classes and carry
// a 16-byte header holding their class (so alignment stays 16, as malloc's);
// a freed block goes onto the freeing thread's list for its class (up to 512
// per class), from which the next allocation of that class on that thread
// is served. Larger blocks, and frees past the cap, go to malloc/free; a
// thread's cached blocks are returned to free() when it exits (the first
// allocation or cached free of a thread registers that). A block may be
// freed by another thread than the one that allocated it (it then joins
// the freeing thread's cache). The aligned (std::align_val_t) forms are not
// replaced: libstdc++ serves them with aligned_alloc/free, apart from these.
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHeader = 16;
constexpr std::size_t kGranule = 16;
constexpr std::size_t kClasses = 32;  // classes 1..32: up to 512 bytes
constexpr int kMaxCachedPerClass = 512;

struct FreeBlock {
  FreeBlock* next;
};

// Trivially destructible, so it stays usable while other thread_local objects
// are destroyed at thread exit (their destructors may still free memory).
struct ThreadCache {
  FreeBlock* head[kClasses];
  int count[kClasses];
  bool closed;
};
thread_local ThreadCache cache{};

struct ThreadCacheCloser {
  ~ThreadCacheCloser() {
    cache.closed = true;
    for (std::size_t c = 0; c < kClasses; ++c)
      while (FreeBlock* b = cache.head[c]) {
        cache.head[c] = b->next;
        std::free(reinterpret_cast<char*>(b) - kHeader);
      }
  }
};
thread_local ThreadCacheCloser closer;

void* allocate(std::size_t size) {
  const std::size_t cls = size == 0 ? 1 : (size + kGranule - 1) / kGranule;
  if (cls <= kClasses) {
    ThreadCache& c = cache;
    if (FreeBlock* b = c.head[cls - 1]) {
      c.head[cls - 1] = b->next;
      --c.count[cls - 1];
      return b;
    }
    (void)&closer;  // registers the thread's closer on its first allocation
    char* raw = static_cast<char*>(std::malloc(kHeader + cls * kGranule));
    if (raw == nullptr) throw std::bad_alloc();
    *reinterpret_cast<std::size_t*>(raw) = cls;
    return raw + kHeader;
  }
  char* raw = static_cast<char*>(std::malloc(kHeader + size));
  if (raw == nullptr) throw std::bad_alloc();
  *reinterpret_cast<std::size_t*>(raw) = 0;  // not cached
  return raw + kHeader;
}

void release(void* p) noexcept {
  if (p == nullptr) return;
  char* raw = static_cast<char*>(p) - kHeader;
  const std::size_t cls = *reinterpret_cast<const std::size_t*>(raw);
  ThreadCache& c = cache;
  if (cls >= 1 && cls <= kClasses && !c.closed && c.count[cls - 1] < kMaxCachedPerClass) {
    // A thread may free blocks it never allocated (another thread's): its
    // closer must be registered before the first block joins its cache, or
    // the cache is never returned when the thread exits.
    (void)&closer;
    FreeBlock* b = static_cast<FreeBlock*>(p);
    b->next = c.head[cls - 1];
    c.head[cls - 1] = b;
    ++c.count[cls - 1];
    return;
  }
  std::free(raw);
}

}  // namespace

void* operator new(std::size_t size) { return allocate(size); }
void* operator new[](std::size_t size) { return allocate(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { release(p); }
