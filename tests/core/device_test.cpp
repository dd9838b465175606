#include "cdm/core/device.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/cuda.h>

#include "cdm/core/error.h"

namespace cdm {
namespace {

TEST(Device, ParsesCpuAndAuto) {
  EXPECT_EQ(parse_device("cpu"), torch::Device(torch::kCPU));
  const auto a = parse_device("auto");
  EXPECT_EQ(a.is_cuda(), torch::cuda::is_available());
}

TEST(Device, RejectsUnknownSpecs) {
  EXPECT_THROW(parse_device("gpu"), ConfigError);
  EXPECT_THROW(parse_device("cuda:x"), ConfigError);
  EXPECT_THROW(parse_device("cuda:-1"), ConfigError);
}

TEST(Device, ExplicitCudaWithoutCudaIsAnError) {
  if (torch::cuda::is_available()) GTEST_SKIP() << "CUDA present";
  try {
    parse_device("cuda");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("CUDA is not available"));
  }
  EXPECT_THROW(parse_device("cuda:1"), ConfigError);
}

TEST(Device, ParsesCuda_CUDA) {
  if (!torch::cuda::is_available()) GTEST_SKIP() << "no CUDA device";
  EXPECT_EQ(parse_device("cuda"), torch::Device(torch::kCUDA, 0));
  EXPECT_EQ(parse_device("cuda:0"), torch::Device(torch::kCUDA, 0));
}

TEST(Device, ThreadsMustBePositiveAndAreApplied) {
  EXPECT_THROW(set_threads(0), ConfigError);
  EXPECT_THROW(set_threads(-3), ConfigError);
  set_threads(2);
  EXPECT_EQ(at::get_num_threads(), 2);
  set_threads(1);
  EXPECT_EQ(at::get_num_threads(), 1);
}

}  // namespace
}  // namespace cdm
