#pragma once
// A per-thread cap on the heap memory requested through operator new while a scope is
// active: a request that would take the scope's total past its limit throws std::bad_alloc
// before anything is allocated, and the scope remembers the refused size. Readers of
// untrusted binary files use it around a third-party deserialiser that sizes strings and
// vectors from length fields before it reads their contents.
//
// The budget works through a replacement of the global (non-aligned) operator new/delete
// family and of mrpt::aligned_malloc (MRPT's aligned containers), defined in
// AllocationBudget.cpp and linked into every program that uses this class; outside a scope
// both behave as the functions they replace. Other threads, and memory allocated with malloc
// directly (Eigen, OpenCV: allocated without being filled, so it costs no resident memory until
// the reader writes the bytes the file really has), are not counted.
#include <cstddef>

namespace cinechaser {

class AllocationBudget {
 public:
  /// Caps this thread's operator-new requests at `limit_bytes` in total until destruction.
  /// Scopes do not nest: constructing one while another is active on the thread throws
  /// std::logic_error.
  explicit AllocationBudget(std::size_t limit_bytes);
  ~AllocationBudget();
  AllocationBudget(const AllocationBudget&) = delete;
  AllocationBudget& operator=(const AllocationBudget&) = delete;

  /// Bytes requested so far in the scope (allocations granted, frees not subtracted).
  std::size_t used() const;
  /// The size of the first request refused, 0 if none was.
  std::size_t refused() const;
  std::size_t limit() const { return limit_; }

 private:
  std::size_t limit_;
};

}  // namespace cinechaser
