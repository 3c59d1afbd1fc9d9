#include <cinechaser/io/AllocationBudget.h>
#include <gtest/gtest.h>
#include <mrpt/core/aligned_allocator.h>
#include <mrpt/core/aligned_std_vector.h>

#include <memory>
#include <new>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace cinechaser {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

TEST(AllocationBudget, RefusesARequestOverTheLimitBeforeAllocating) {
  AllocationBudget budget(kMiB);
  std::string s;
  EXPECT_THROW(s.resize(std::size_t{3} << 30), std::bad_alloc);  // a 3 GiB string
  EXPECT_EQ(budget.refused(), (std::size_t{3} << 30) + 1);
  EXPECT_LT(budget.used(), kMiB);  // nothing of the refused request was charged
  // Requests within what is left still succeed.
  std::vector<char> small(1000);
  EXPECT_GE(budget.used(), 1000u);
}

TEST(AllocationBudget, CountsRequestsInTotalNotOneByOne) {
  AllocationBudget budget(10 * kMiB);
  std::vector<std::unique_ptr<char[]>> held;
  for (int i = 0; i < 9; ++i) held.emplace_back(new char[kMiB]);
  EXPECT_GE(budget.used(), 9 * kMiB);
  held.clear();  // frees are not subtracted
  EXPECT_THROW(held.emplace_back(new char[2 * kMiB]), std::bad_alloc);
  EXPECT_EQ(budget.refused(), 2 * kMiB);
  // The nothrow forms answer null instead.
  EXPECT_EQ(new (std::nothrow) char[2 * kMiB], nullptr);
}

TEST(AllocationBudget, ChargesMrptAlignedContainers) {
  AllocationBudget budget(kMiB);
  mrpt::aligned_std_vector<float> v;
  EXPECT_THROW(v.resize(std::size_t{1} << 28), std::bad_alloc);  // 1 GiB of floats
  EXPECT_EQ(budget.refused(), std::size_t{1} << 30);
  v.resize(1000);
  EXPECT_EQ(v.size(), 1000u);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % MRPT_MAX_ALIGN_BYTES, 0u);
}

TEST(AllocationBudget, EndsWithItsScopeAndStaysOnItsThread) {
  {
    AllocationBudget budget(kMiB);
    std::thread other([] {
      std::vector<char> big(64 * kMiB);  // another thread is not charged
      EXPECT_EQ(big.size(), 64 * kMiB);
    });
    other.join();
    EXPECT_LT(budget.used(), kMiB);
    EXPECT_THROW(AllocationBudget nested(kMiB), std::logic_error);
  }
  std::vector<char> after(64 * kMiB);  // no budget any more
  EXPECT_EQ(after.size(), 64 * kMiB);
}

}  // namespace
}  // namespace cinechaser
