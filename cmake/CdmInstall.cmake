# `cmake --install`: the headers, the static libraries, the `cdm` program and a CMake package, so
# that a project of the user's does
#
#   find_package(cdm REQUIRED)
#   target_link_libraries(my_program PRIVATE cdm::cdm)
#
# (experiments/examples/custom_env is such a project). cdm::cdm is everything: the method
# (cdm::lib), the environments (cdm::envs), the baselines and the experiments layer with the
# algorithm registry, the training loop and the presets (cdm::experiments).

include(CMakePackageConfigHelpers)

get_property(cdm_libraries GLOBAL PROPERTY CDM_LIBRARIES)
set(cdm_export_names cdm_core core cdm_envs envs cdm_lib lib cdm_baselines baselines cdm_app experiments)
while(cdm_export_names)
  list(POP_FRONT cdm_export_names target export_name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name})
endwhile()

add_library(cdm_framework INTERFACE)
target_link_libraries(cdm_framework INTERFACE cdm_app)
set_target_properties(cdm_framework PROPERTIES EXPORT_NAME cdm)

install(TARGETS ${cdm_libraries} cdm_framework EXPORT cdmTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cdm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir cdm envs baselines experiments)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir}
    FILES_MATCHING PATTERN "*.h" PATTERN "examples" EXCLUDE)
endforeach()
install(FILES ${PROJECT_BINARY_DIR}/generated/cdm/core/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cdm/core)

set(cdm_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/cdm)
install(EXPORT cdmTargets NAMESPACE cdm:: DESTINATION ${cdm_cmake_dir})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/cdmConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cdmConfig.cmake INSTALL_DESTINATION ${cdm_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cdmConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cdmConfig.cmake ${PROJECT_BINARY_DIR}/cdmConfigVersion.cmake
  DESTINATION ${cdm_cmake_dir})
