file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(cdm_bench ${bench_srcs})
target_link_libraries(cdm_bench PRIVATE cdm_app benchmark::benchmark Eigen3::Eigen)
cdm_warnings(cdm_bench)
cdm_use_torch_pch(cdm_bench)
cdm_link_allocator(cdm_bench)

# The benchmarks as a smoke test of the fast suite: one short run of each at its smallest size
# (CDM_BENCH_SMOKE=1: schedules shrunk, no minimum time; bench/smoke.h), so they cannot rot. MBPO's
# published schedule per 1,000 env steps (BM_TrainSteps/mbpo, minutes each) is left out: its code is
# BM_TrainSteps' for SAC and CDM, and BM_MbpoIteration runs MBPO's.
if(CDM_BUILD_TESTS)
  add_test(NAME bench.smoke COMMAND cdm_bench --device=cpu --benchmark_min_time=0.001 --benchmark_filter=-BM_TrainSteps/mbpo)
  set_tests_properties(bench.smoke PROPERTIES LABELS "fast" TIMEOUT 600 ENVIRONMENT CDM_BENCH_SMOKE=1)
  # A device that is not there is an error naming it (no GPU here; on a GPU machine, index 99).
  add_test(NAME bench.device_error COMMAND cdm_bench --device=cuda:99)
  set_tests_properties(bench.device_error PROPERTIES LABELS "fast"
    PASS_REGULAR_EXPRESSION "error: device 'cuda:99'( requested but CUDA is not available|: only [0-9]+ CUDA device)")
endif()
