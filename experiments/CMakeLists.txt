# The training presets in configs/ are embedded so `cdm train` finds them from any directory.
# One folder per algorithm: configs/<algo>/<preset>[-<env>].yaml, embedded as "<algo>/<preset>".
file(GLOB cdm_presets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/configs/*/*.yaml)
list(SORT cdm_presets)
set(cdm_presets_cpp ${PROJECT_BINARY_DIR}/generated/experiments/embedded_presets.cpp)
cdm_embed_text_files(OUT ${cdm_presets_cpp} NAMESPACE cdm::experiments::detail ARRAY kPresets
  BASE ${CMAKE_CURRENT_SOURCE_DIR}/configs FILES ${cdm_presets})

# The commit, tree state and build type of this build (experiments/build_info.h), refreshed before
# every build of cdm_app; the source changes only when they do.
set(cdm_build_info_cpp ${PROJECT_BINARY_DIR}/generated/experiments/build_info.cpp)
set(cdm_build_info_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${cdm_build_info_cpp} -DBUILD_TYPE=${CMAKE_BUILD_TYPE})
execute_process(COMMAND ${CMAKE_COMMAND} ${cdm_build_info_args} -P ${PROJECT_SOURCE_DIR}/cmake/CdmBuildInfo.cmake)
add_custom_target(cdm_build_info
  COMMAND ${CMAKE_COMMAND} ${cdm_build_info_args} -P ${PROJECT_SOURCE_DIR}/cmake/CdmBuildInfo.cmake
  BYPRODUCTS ${cdm_build_info_cpp} VERBATIM)
set_source_files_properties(${cdm_build_info_cpp} PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)

cdm_library(cdm_app DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE "/main\\.cpp$" "/examples/"
  EXTRA ${cdm_presets_cpp} ${cdm_build_info_cpp}
  DEPS cdm_lib cdm_baselines CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(cdm_app cdm_build_info)
target_include_directories(cdm_app PRIVATE ${CDM_CAIRO_INCLUDE_DIR})
target_link_libraries(cdm_app PUBLIC OpenGL::EGL ${CDM_CAIRO_LIBRARY})
add_executable(cdm main.cpp)
target_link_libraries(cdm PRIVATE cdm_app)
cdm_warnings(cdm)
cdm_link_allocator(cdm)
