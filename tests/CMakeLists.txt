# One test binary for the whole suite (LibTorch headers make every binary costly).
file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cdm_tests ${test_srcs})
target_link_libraries(cdm_tests PRIVATE cdm_app GTest::gtest GTest::gmock)
target_include_directories(cdm_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(cdm_tests PRIVATE
  CDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CDM_BINARY_DIR="${PROJECT_BINARY_DIR}")
cdm_warnings(cdm_tests)
target_precompile_headers(cdm_tests PRIVATE <torch/torch.h> <gtest/gtest.h> <vector> <string>)
cdm_link_allocator(cdm_tests)

include(GoogleTest)
# Fast suite (unit + smoke): everything except suites named Slow*.
gtest_discover_tests(cdm_tests TEST_FILTER "-Slow*" DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "fast")
# Slow learning thresholds: labelled, run with `make test-slow`.
gtest_discover_tests(cdm_tests TEST_FILTER "Slow*" DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "slow" TIMEOUT 7200)

# The installed program itself: exit codes and messages.
add_test(NAME cli.version COMMAND cdm --version)
set_tests_properties(cli.version PROPERTIES LABELS "fast" PASS_REGULAR_EXPRESSION "^cdm [0-9]+\\.[0-9]+")
add_test(NAME cli.unknown_env COMMAND cdm rollout --env nosuch --random 3)
set_tests_properties(cli.unknown_env PROPERTIES LABELS "fast" WILL_FAIL TRUE)
add_test(NAME cli.envs COMMAND cdm envs)
set_tests_properties(cli.envs PROPERTIES LABELS "fast" PASS_REGULAR_EXPRESSION "pendulum")


# The framework as a library: install it, build experiments/examples/custom_env against the
# installed tree with find_package(cdm), run it.
add_test(NAME install.custom_env
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/examples/custom_env_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install.custom_env PROPERTIES LABELS "fast" TIMEOUT 900)

# `cdm sweep --backend slurm` on a single-node Slurm cluster started for the test (installs
# slurm-wlm and munge when missing; skipped where the daemons cannot start).
add_test(NAME slurm.sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/slurm_sweep_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.sweep PROPERTIES LABELS "fast" TIMEOUT 900 SKIP_RETURN_CODE 77)
