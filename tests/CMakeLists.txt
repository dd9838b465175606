# One test binary for the whole suite (LibTorch headers make every binary costly).
file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cdm_tests ${test_srcs})
target_link_libraries(cdm_tests PRIVATE cdm_app GTest::gtest GTest::gmock)
target_include_directories(cdm_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(cdm_tests PRIVATE
  CDM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" CDM_BINARY_DIR="${PROJECT_BINARY_DIR}")
cdm_warnings(cdm_tests)
cdm_use_torch_pch(cdm_tests)
cdm_link_allocator(cdm_tests)

# One CTest test per GoogleTest suite (TEST, TEST_F, TEST_P and their instantiations), read from the
# sources when CMake configures (an edited test file configures again): each process start loads
# LibTorch (about 0.5 s of CPU), so 100 suites cost a fifth of 450 single tests. The fast suite is
# every suite but those named Slow* (the learning thresholds of `make test-slow`). A filter that
# matches no test fails. `ctest -R Suite` runs one suite; `build/bin/cdm_tests --gtest_filter=...`
# one test.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${test_srcs})
set(cdm_test_suites "")
foreach(src ${test_srcs})
  file(STRINGS ${src} lines REGEX "^TEST(_F|_P)?\\([A-Za-z0-9_]+,")
  foreach(line ${lines})
    string(REGEX REPLACE "^TEST(_F|_P)?\\(([A-Za-z0-9_]+),.*" "\\2" suite "${line}")
    list(APPEND cdm_test_suites ${suite})
  endforeach()
endforeach()
list(REMOVE_DUPLICATES cdm_test_suites)
list(SORT cdm_test_suites)
foreach(suite ${cdm_test_suites})
  add_test(NAME ${suite} COMMAND cdm_tests --gtest_filter=${suite}.*:*/${suite}.*)
  if(suite MATCHES "^Slow")
    set_tests_properties(${suite} PROPERTIES LABELS "slow" TIMEOUT 7200)
  else()
    set_tests_properties(${suite} PROPERTIES LABELS "fast" TIMEOUT 1500)
  endif()
  set_tests_properties(${suite} PROPERTIES FAIL_REGULAR_EXPRESSION "Running 0 tests from 0 test suites")
endforeach()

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
# Tasks past a one-minute time limit and a task requeued by `scontrol requeue` resume their runs to
# the uninterrupted run's metrics (minutes of runs: slow).
add_test(NAME slurm.requeue
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiments/slurm_requeue_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm.requeue PROPERTIES LABELS "slow" TIMEOUT 1800 SKIP_RETURN_CODE 77)

# The API reference (`make docs`): Doxygen over the public headers with every warning an error.
find_program(CDM_DOXYGEN doxygen)
if(CDM_DOXYGEN)
  add_test(NAME docs.api COMMAND ${CMAKE_COMMAND} -E env CDM_DOCS_OUT=${PROJECT_BINARY_DIR}/docs-test
           ${CDM_DOXYGEN} docs/api/Doxyfile WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME docs.api COMMAND sh -c "echo 'doxygen is not installed (cmake/setup.sh installs it)'; exit 77")
endif()
set_tests_properties(docs.api PROPERTIES LABELS "fast" TIMEOUT 300 SKIP_RETURN_CODE 77)
