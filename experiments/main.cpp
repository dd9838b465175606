// The `cdm` program: a thin entry point over the experiments library.

#include <iostream>

#include "experiments/cli.h"
#include "experiments/runtime.h"

int main(int argc, char** argv) {
  cdm::experiments::tune_runtime();
  return cdm::experiments::cdm_main(argc, argv, std::cout, std::cerr);
}
