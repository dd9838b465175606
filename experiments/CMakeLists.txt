# The training presets in configs/ are embedded so `cdm train` finds them from any directory.
# One folder per algorithm: configs/<algo>/<preset>[-<env>].yaml, embedded as "<algo>/<preset>".
file(GLOB cdm_presets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/configs/*/*.yaml)
list(SORT cdm_presets)
set(cdm_presets_cpp ${PROJECT_BINARY_DIR}/generated/experiments/embedded_presets.cpp)
cdm_embed_text_files(OUT ${cdm_presets_cpp} NAMESPACE cdm::experiments::detail ARRAY kPresets
  BASE ${CMAKE_CURRENT_SOURCE_DIR}/configs FILES ${cdm_presets})

cdm_library(cdm_app DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE "/main\\.cpp$" "/examples/" EXTRA ${cdm_presets_cpp}
  DEPS cdm_lib cdm_baselines CLI11::CLI11 nlohmann_json::nlohmann_json)
add_executable(cdm main.cpp)
target_link_libraries(cdm PRIVATE cdm_app)
cdm_warnings(cdm)
cdm_link_allocator(cdm)
