cdm_library(cdm_app DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE "/main\\.cpp$"
  DEPS cdm_lib cdm_baselines CLI11::CLI11 nlohmann_json::nlohmann_json)
if(CDM_JEMALLOC_LIBRARY)
  target_compile_definitions(cdm_app PRIVATE CDM_HAVE_JEMALLOC=1)
endif()
add_executable(cdm main.cpp)
target_link_libraries(cdm PRIVATE cdm_app)
cdm_warnings(cdm)
cdm_link_allocator(cdm)
