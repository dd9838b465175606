# Build helpers shared by every CDM target.

# ccache, when installed. Precompiled headers need ccache's pch sloppiness.
find_program(CDM_CCACHE ccache)
if(CDM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
      ${CDM_CCACHE})
  message(STATUS "CDM: using ccache ${CDM_CCACHE}")
endif()

# cdm_warnings(target): the project's warning set.
function(cdm_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# cdm_use_torch_pch(target): precompiled LibTorch headers, built once per target.
function(cdm_use_torch_pch target)
  target_precompile_headers(${target} PRIVATE <torch/torch.h> <vector> <string> <memory>)
endfunction()

# cdm_library(name DIR dir [EXCLUDE files...] DEPS deps...): a static library of
# every .cpp under dir (the folder is the unit of architecture).
function(cdm_library name)
  cmake_parse_arguments(ARG "" "DIR" "EXCLUDE;DEPS;EXTRA" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${ARG_DIR}/*.cpp)
  foreach(ex ${ARG_EXCLUDE})
    list(FILTER srcs EXCLUDE REGEX "${ex}")
  endforeach()
  if(NOT srcs AND NOT ARG_EXTRA)
    # A folder without sources yet: an interface target keeps the graph whole.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(${name} STATIC ${srcs} ${ARG_EXTRA})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  cdm_warnings(${name})
  cdm_use_torch_pch(${name})
endfunction()

# cdm_link_allocator(target): jemalloc when available.
# Programs link it; the experiments library is told so (runtime.cpp then skips
# the glibc tuning).
function(cdm_link_allocator target)
  if(CDM_JEMALLOC_LIBRARY)
    target_link_libraries(${target} PRIVATE ${CDM_JEMALLOC_LIBRARY})
  endif()
endfunction()
