cdm_library(cdm_baselines DIR ${CMAKE_CURRENT_SOURCE_DIR} DEPS cdm_lib)
