# The MJCF models in assets/ are embedded in the library as raw string literals, so
# every program finds them without a path. Editing an asset re-runs this step.
file(GLOB cdm_env_assets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/*.xml)
list(SORT cdm_env_assets)
set(cdm_embedded_entries "")
foreach(asset ${cdm_env_assets})
  get_filename_component(asset_name ${asset} NAME_WE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${asset})
  file(READ ${asset} asset_text)
  string(FIND "${asset_text}" ")cdm_mjcf\"" delimiter_at)
  if(NOT delimiter_at EQUAL -1)
    message(FATAL_ERROR "${asset} contains the raw-string delimiter )cdm_mjcf\"")
  endif()
  string(APPEND cdm_embedded_entries
    "    {\"${asset_name}\", R\"cdm_mjcf(${asset_text})cdm_mjcf\", sizeof(R\"cdm_mjcf(${asset_text})cdm_mjcf\") - 1},\n")
endforeach()
set(cdm_embedded_cpp ${PROJECT_BINARY_DIR}/generated/envs/embedded_models.cpp)
file(CONFIGURE OUTPUT ${cdm_embedded_cpp} @ONLY CONTENT
"// Generated from envs/assets/*.xml by envs/CMakeLists.txt; do not edit.
#include <cstddef>

namespace cdm::envs::detail {
struct EmbeddedText {
  const char* name;
  const char* text;
  std::size_t size;
};
extern const EmbeddedText kEmbeddedModels[];
extern const std::size_t kEmbeddedModelCount;
const EmbeddedText kEmbeddedModels[] = {
@cdm_embedded_entries@};
const std::size_t kEmbeddedModelCount = sizeof(kEmbeddedModels) / sizeof(kEmbeddedModels[0]);
}  // namespace cdm::envs::detail
")
set_source_files_properties(${cdm_embedded_cpp} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)

cdm_library(cdm_envs DIR ${CMAKE_CURRENT_SOURCE_DIR} EXTRA ${cdm_embedded_cpp} DEPS cdm_core mujoco::mujoco)
