configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.h.in ${PROJECT_BINARY_DIR}/generated/cdm/core/version.h @ONLY)
cdm_library(cdm_core DIR ${CMAKE_CURRENT_SOURCE_DIR}
  DEPS torch fmt::fmt spdlog::spdlog yaml-cpp ZLIB::ZLIB Threads::Threads)
