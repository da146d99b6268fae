#pragma once
// Counts the calling thread's heap allocations, to prove the RT loop allocates nothing while it
// ticks. Replaces the global operator new/delete: include it in exactly ONE source file of a
// test binary. thread_local of a trivial type needs no allocation itself.

#include <cstdint>
#include <cstdlib>
#include <new>

inline thread_local std::uint64_t thread_allocations = 0;

// GCC 12 at -O1 and above, once it inlines these replacements, warns that free() is called on
// memory from operator new: it is from malloc here, so the pairing is right.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  ++thread_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop
