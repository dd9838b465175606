// Entry point of the test suite: quiet logging, one intra-op thread, seeded.

#include <gtest/gtest.h>

#include "cdm/core/device.h"
#include "cdm/core/logging.h"
#include "experiments/runtime.h"

int main(int argc, char** argv) {
  cdm::experiments::tune_runtime();
  ::testing::InitGoogleTest(&argc, argv);
  cdm::init_logging("warn");
  cdm::set_threads(1);
  return RUN_ALL_TESTS();
}
