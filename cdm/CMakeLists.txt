# libcdm: the method and its parts (cdm/core is built separately as cdm_core).
cdm_library(cdm_lib DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE "/core/" DEPS cdm_envs)
