#include <cinechaser/io/AllocationBudget.h>
#include <mrpt/core/aligned_allocator.h>

#include <cstdlib>
#include <new>
#include <stdexcept>

namespace cinechaser {
namespace {

struct BudgetState {
  bool active = false;
  std::size_t limit = 0;
  std::size_t used = 0;
  std::size_t refused = 0;
};

// Trivially constructible, so it is usable from operator new at any time (no TLS init guard).
thread_local BudgetState t_budget;

/// Throws std::bad_alloc when a request of `n` bytes would exceed the active budget.
inline void charge(std::size_t n) {
  BudgetState& b = t_budget;
  if (!b.active) return;
  if (n > b.limit - b.used) {
    if (b.refused == 0) b.refused = n;
    throw std::bad_alloc();
  }
  b.used += n;
}

void* allocate(std::size_t n) {
  charge(n);
  if (n == 0) n = 1;
  for (;;) {
    if (void* p = std::malloc(n)) return p;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

/// mrpt::aligned_malloc's contract (size rounded up to a multiple of the alignment, memory
/// released with free), charged to the active budget; inside a budget a failure throws
/// std::bad_alloc rather than returning null to MRPT's containers, which do not check.
void* allocateAligned(std::size_t n, std::size_t alignment) {
  if (alignment != 0 && n % alignment != 0) n = (n / alignment + 1) * alignment;
  charge(n);
  void* p = std::aligned_alloc(alignment, n);
  if (p == nullptr && t_budget.active) {
    if (t_budget.refused == 0) t_budget.refused = n;
    throw std::bad_alloc();
  }
  return p;
}

void* allocateNoThrow(std::size_t n) noexcept {
  try {
    return allocate(n);
  } catch (...) {
    return nullptr;
  }
}

}  // namespace

AllocationBudget::AllocationBudget(std::size_t limit_bytes) : limit_(limit_bytes) {
  if (t_budget.active) throw std::logic_error("AllocationBudget: scopes do not nest");
  t_budget = BudgetState{true, limit_bytes, 0, 0};
}

AllocationBudget::~AllocationBudget() { t_budget = BudgetState{}; }

std::size_t AllocationBudget::used() const { return t_budget.used; }
std::size_t AllocationBudget::refused() const { return t_budget.refused; }

}  // namespace cinechaser

// MRPT's containers of aligned elements (points maps, range scans, dynamic matrices) allocate
// through mrpt::aligned_malloc rather than operator new: this definition interposes the one of
// libmrpt-core (same contract, plus the budget).
namespace mrpt {
void* aligned_malloc(std::size_t size, std::size_t alignment) {
  return cinechaser::allocateAligned(size, alignment);
}
}  // namespace mrpt

// The replaceable global allocation functions ([new.delete.single], [new.delete.array]), all
// non-aligned forms so that new and delete always pair malloc with free (the aligned forms
// stay the runtime's and pair among themselves).
void* operator new(std::size_t n) { return cinechaser::allocate(n); }
void* operator new[](std::size_t n) { return cinechaser::allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return cinechaser::allocateNoThrow(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return cinechaser::allocateNoThrow(n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
