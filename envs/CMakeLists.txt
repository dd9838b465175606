cdm_library(cdm_envs DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS cdm_core)
