#pragma once
// Counts LibTorch's CPU tensor-buffer allocations while in scope (the allocator is wrapped, not replaced).

#include <atomic>
#include <cstdint>

#include <c10/core/CPUAllocator.h>

namespace cdm::test {

class CountingCpuAllocator final : public c10::Allocator {
 public:
  CountingCpuAllocator() : inner_(c10::GetCPUAllocator()) { c10::SetCPUAllocator(this, kPriority); }
  ~CountingCpuAllocator() override { c10::SetCPUAllocator(inner_, kPriority); }
  CountingCpuAllocator(const CountingCpuAllocator&) = delete;
  CountingCpuAllocator& operator=(const CountingCpuAllocator&) = delete;

  c10::DataPtr allocate(size_t bytes) const override {
    ++count_;
    return inner_->allocate(bytes);
  }
  c10::DeleterFnPtr raw_deleter() const override { return inner_->raw_deleter(); }
  int64_t count() const { return count_.load(); }

 private:
  static constexpr uint8_t kPriority = 200;
  c10::Allocator* inner_;
  mutable std::atomic<int64_t> count_{0};
};

}  // namespace cdm::test
