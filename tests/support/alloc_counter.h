// Heap allocation counting for the real-time tests (glibc): operator new is replaced to catch std
// containers, and malloc & co. are interposed because Eigen allocates with std::malloc (glibc's own
// allocator stays underneath, reached through its __libc_ aliases). Include in ONE file per test binary.
// Under AddressSanitizer (scripts/sanitize.sh) ASan owns malloc: replacing it crashed at ASan's start-up and
// would bypass its checks, so mallocs are counted by ASan's allocator hook (which also sees what new allocates);
// operator new is still replaced and counted, on top of the intercepted malloc.
#pragma once

#if defined(__SANITIZE_ADDRESS__)
#define SAG_ALLOC_COUNTER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SAG_ALLOC_COUNTER_ASAN 1
#endif
#endif

#include <atomic>
#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_news{0};
std::atomic<long> g_mallocs{0};
}  // namespace

#ifdef SAG_ALLOC_COUNTER_ASAN
// From sanitizer/allocator_interface.h (clang ships the header, GCC only the runtime).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void countingMallocHook(const volatile void*, std::size_t) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
}
void noFreeHook(const volatile void*) {}
[[maybe_unused]] const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(countingMallocHook, noFreeHook);
// ASan intercepts these: its checks stay on for what new allocates.
void* rawAlloc(std::size_t n, std::size_t align) {
  void* p = nullptr;
  if (align > alignof(std::max_align_t)) return posix_memalign(&p, align, n) == 0 ? p : nullptr;
  return std::malloc(n);
}
void rawFree(void* p) { std::free(p); }
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_realloc(p, n);
}
void* memalign(std::size_t a, std::size_t n) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) ++g_mallocs;
  return __libc_memalign(a, n);
}
void* aligned_alloc(std::size_t a, std::size_t n) noexcept { return memalign(a, n); }
int posix_memalign(void** p, std::size_t a, std::size_t n) noexcept {
  *p = memalign(a, n);
  return *p ? 0 : ENOMEM;
}
void free(void* p) noexcept { __libc_free(p); }
}

namespace {
void* rawAlloc(std::size_t n, std::size_t align) {
  return align > alignof(std::max_align_t) ? __libc_memalign(align, n) : __libc_malloc(n);
}
void rawFree(void* p) { __libc_free(p); }
}  // namespace
#endif  // SAG_ALLOC_COUNTER_ASAN

namespace {
void* countedNew(std::size_t n, std::size_t align) {
  const bool counting = g_counting.load(std::memory_order_relaxed);
  if (counting) ++g_news;
  void* p = rawAlloc(n ? n : 1, align);
#ifdef SAG_ALLOC_COUNTER_ASAN
  if (counting && p) --g_mallocs;  // ASan's hook counted the malloc underneath this new: one allocation
#endif
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return countedNew(n, 0); }
void* operator new[](std::size_t n) { return countedNew(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) {
  return countedNew(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return countedNew(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return countedNew(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return countedNew(n, 0);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { rawFree(p); }
void operator delete[](void* p) noexcept { rawFree(p); }
void operator delete(void* p, std::size_t) noexcept { rawFree(p); }
void operator delete[](void* p, std::size_t) noexcept { rawFree(p); }
void operator delete(void* p, std::align_val_t) noexcept { rawFree(p); }
void operator delete[](void* p, std::align_val_t) noexcept { rawFree(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { rawFree(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { rawFree(p); }


// Counts heap allocations (new + malloc) made while alive.
class AllocationScope {
 public:
  AllocationScope() : news0_(g_news.load()), mallocs0_(g_mallocs.load()) { g_counting.store(true); }
  ~AllocationScope() { g_counting.store(false); }
  long count() const { return (g_news.load() - news0_) + (g_mallocs.load() - mallocs0_); }

 private:
  long news0_, mallocs0_;
};
