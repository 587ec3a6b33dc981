// Heap allocation counting for the real-time tests (glibc): operator new is replaced to catch std
// containers, and malloc & co. are interposed because Eigen allocates with std::malloc (glibc's own
// allocator stays underneath, reached through its __libc_ aliases). Include in ONE file per test binary.
#pragma once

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
void* countedNew(std::size_t n, std::size_t align) {
  if (g_counting.load(std::memory_order_relaxed)) ++g_news;
  void* p = align > alignof(std::max_align_t) ? __libc_memalign(align, n ? n : 1)
                                              : __libc_malloc(n ? n : 1);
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
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }


// Counts heap allocations (new + malloc) made while alive.
class AllocationScope {
 public:
  AllocationScope() : news0_(g_news.load()), mallocs0_(g_mallocs.load()) { g_counting.store(true); }
  ~AllocationScope() { g_counting.store(false); }
  long count() const { return (g_news.load() - news0_) + (g_mallocs.load() - mallocs0_); }

 private:
  long news0_, mallocs0_;
};
