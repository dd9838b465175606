# Fuzz targets: one program per input format. With CDM_FUZZ (clang) they link libFuzzer and are
# coverage-guided (`make fuzz`); otherwise standalone_main.cpp drives them with the corpus and its
# random mutations. Each runs ≈ 10 s in the fast suite, writing what it finds to a scratch corpus
# in the build tree, never to fuzz/corpus/.
set(cdm_fuzz_targets config set csv metrics checkpoint)
if(NOT CDM_FUZZ)
  add_library(cdm_fuzz_standalone OBJECT standalone_main.cpp)
  target_link_libraries(cdm_fuzz_standalone PRIVATE cdm_core)
  target_include_directories(cdm_fuzz_standalone PRIVATE ${PROJECT_SOURCE_DIR})
endif()
foreach(t ${cdm_fuzz_targets})
  add_executable(cdm_fuzz_${t} ${t}_fuzz.cpp)
  target_link_libraries(cdm_fuzz_${t} PRIVATE cdm_app)
  target_include_directories(cdm_fuzz_${t} PRIVATE ${PROJECT_SOURCE_DIR})
  cdm_warnings(cdm_fuzz_${t})
  cdm_use_torch_pch(cdm_fuzz_${t})
  if(CDM_FUZZ)
    target_link_options(cdm_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(cdm_fuzz_${t} PRIVATE cdm_fuzz_standalone)
  endif()
  if(CDM_BUILD_TESTS)
    set(work ${CMAKE_CURRENT_BINARY_DIR}/work/${t})
    file(MAKE_DIRECTORY ${work})
    add_test(NAME fuzz.${t}
      COMMAND cdm_fuzz_${t} -max_total_time=10 -seed=1 -rss_limit_mb=4096 ${work}
              ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
    set_tests_properties(fuzz.${t} PROPERTIES LABELS "fast" TIMEOUT 300)
  endif()
endforeach()
