# The MJCF models in assets/ are embedded in the library as raw string literals, so
# every program finds them without a path. Editing an asset re-runs this step.
file(GLOB cdm_env_assets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/*.xml)
list(SORT cdm_env_assets)
set(cdm_embedded_cpp ${PROJECT_BINARY_DIR}/generated/envs/embedded_models.cpp)
cdm_embed_text_files(OUT ${cdm_embedded_cpp} NAMESPACE cdm::envs::detail ARRAY kEmbeddedModels
  FILES ${cdm_env_assets})

cdm_library(cdm_envs DIR ${CMAKE_CURRENT_SOURCE_DIR} EXTRA ${cdm_embedded_cpp} DEPS cdm_core mujoco::mujoco)
