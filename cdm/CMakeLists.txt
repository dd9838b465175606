# libcdm: the method and its parts (cdm/core is built separately as cdm_core).
cdm_library(cdm_lib DIR ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE "/core/" DEPS cdm_envs)
# Eigen (header-only, used privately: the certificate's generalised eigenproblems).
target_include_directories(cdm_lib SYSTEM PRIVATE ${EIGEN3_INCLUDE_DIRS})
if(CDM_ONEDNN_INCLUDE_DIR AND CDM_ONEDNN_LIBRARY)
  target_compile_definitions(cdm_lib PRIVATE CDM_WITH_ONEDNN)
  target_include_directories(cdm_lib SYSTEM PRIVATE ${CDM_ONEDNN_INCLUDE_DIR})
  target_link_libraries(cdm_lib PRIVATE ${CDM_ONEDNN_LIBRARY})
endif()
