# Build helpers shared by every CDM target.

include(GNUInstallDirs)

# ccache, when installed. Precompiled headers need ccache's pch sloppiness.
find_program(CDM_CCACHE ccache)
if(CDM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env
      "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
      ${CDM_CCACHE})
  message(STATUS "CDM: using ccache ${CDM_CCACHE}")
endif()

# cdm_instrumentation(): the sanitizer and fuzzing instrumentation of every target that follows
# (CDM_SANITIZE: ASan + UBSan with line tables for their reports; CDM_FUZZ: libFuzzer's coverage
# hooks, which need clang).
macro(cdm_instrumentation)
  if(CDM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CDM_FUZZ needs clang (configure with CXX=clang++ CC=clang)")
  endif()
  if(CDM_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -gline-tables-only)
    add_link_options(-fsanitize=address,undefined)
    message(STATUS "CDM: AddressSanitizer + UndefinedBehaviorSanitizer build")
  endif()
  if(CDM_FUZZ)
    add_compile_options(-fsanitize=fuzzer-no-link)
    message(STATUS "CDM: fuzz targets linked against libFuzzer")
  endif()
endmacro()

# cdm_warnings(target): the project's warning set.
function(cdm_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
endfunction()

# cdm_use_torch_pch(target): the precompiled LibTorch headers, built once for the whole build and
# reused by every target: one compilation of <torch/torch.h> for the libraries (position-independent
# code, -fPIC) and one for the programs (-fPIE), since GCC refuses a precompiled header made with the
# other setting. Their owners, cdm_pch and cdm_pch_program, compile one empty source each with the
# flags of the targets that reuse them.
function(cdm_use_torch_pch target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "EXECUTABLE")
    set(owner cdm_pch_program)
  else()
    set(owner cdm_pch)
  endif()
  if(NOT TARGET ${owner})
    set(anchor ${PROJECT_BINARY_DIR}/generated/${owner}.cpp)
    if(type STREQUAL "EXECUTABLE")
      file(WRITE ${anchor}.in "// The program that owns the programs' precompiled header (cmake/CdmHelpers.cmake).\nint main() { return 0; }\n")
      configure_file(${anchor}.in ${anchor} COPYONLY)
      add_executable(${owner} ${anchor})
    else()
      file(WRITE ${anchor}.in "// The library that owns the libraries' precompiled header (cmake/CdmHelpers.cmake).\n")
      configure_file(${anchor}.in ${anchor} COPYONLY)
      add_library(${owner} STATIC ${anchor})
    endif()
    target_link_libraries(${owner} PRIVATE torch fmt::fmt spdlog::spdlog)
    cdm_warnings(${owner})
    target_precompile_headers(${owner} PRIVATE <torch/torch.h> <vector> <string> <memory>)
  endif()
  target_precompile_headers(${target} REUSE_FROM ${owner})
endfunction()

# cdm_library(name DIR dir [EXCLUDE files...] DEPS deps...): a static library of
# every .cpp under dir (the folder is the unit of architecture).
function(cdm_library name)
  cmake_parse_arguments(ARG "" "DIR" "EXCLUDE;DEPS;EXTRA" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${ARG_DIR}/*.cpp)
  foreach(ex ${ARG_EXCLUDE})
    list(FILTER srcs EXCLUDE REGEX "${ex}")
  endforeach()
  set_property(GLOBAL APPEND PROPERTY CDM_LIBRARIES ${name})
  set(includes $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>
               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  if(NOT srcs AND NOT ARG_EXTRA)
    # A folder without sources yet: an interface target keeps the graph whole.
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${includes})
    target_link_libraries(${name} INTERFACE ${ARG_DEPS})
    return()
  endif()
  add_library(${name} STATIC ${srcs} ${ARG_EXTRA})
  target_include_directories(${name} PUBLIC ${includes})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  cdm_warnings(${name})
  cdm_use_torch_pch(${name})
endfunction()

# cdm_link_allocator(target): jemalloc when available.
# Programs link it; experiments/runtime.cpp finds it at run time (mallctl) and tunes it.
function(cdm_link_allocator target)
  if(CDM_JEMALLOC_LIBRARY AND NOT CDM_SANITIZE)  # AddressSanitizer brings its own allocator
    target_link_libraries(${target} PRIVATE ${CDM_JEMALLOC_LIBRARY})
  endif()
endfunction()

# cdm_embed_text_files(OUT file NAMESPACE ns ARRAY name [BASE dir] FILES f...): generates a C++
# source holding each file's text as a raw string literal in `ns::name[]` (entries {name, text,
# size}) with `ns::name_count` (see cdm/core/embedded_text.h), so programs find the files without a
# path. The name is the file's stem, or with BASE its path below BASE without the extension
# (`cdm/efficient`).
function(cdm_embed_text_files)
  cmake_parse_arguments(ARG "" "OUT;NAMESPACE;ARRAY;BASE" "FILES" ${ARGN})
  set(entries "")
  foreach(f ${ARG_FILES})
    if(ARG_BASE)
      file(RELATIVE_PATH stem ${ARG_BASE} ${f})
      string(REGEX REPLACE "\\.[^./]*$" "" stem "${stem}")
    else()
      get_filename_component(stem ${f} NAME_WE)
    endif()
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
    file(READ ${f} text)
    string(FIND "${text}" ")cdm_text\"" delimiter_at)
    if(NOT delimiter_at EQUAL -1)
      message(FATAL_ERROR "${f} contains the raw-string delimiter )cdm_text\"")
    endif()
    string(APPEND entries
      "    {\"${stem}\", R\"cdm_text(${text})cdm_text\", sizeof(R\"cdm_text(${text})cdm_text\") - 1},\n")
  endforeach()
  file(CONFIGURE OUTPUT ${ARG_OUT} @ONLY CONTENT
"// Generated by cdm_embed_text_files (cmake/CdmHelpers.cmake); do not edit.
#include \"cdm/core/embedded_text.h\"

namespace ${ARG_NAMESPACE} {
extern const cdm::EmbeddedText ${ARG_ARRAY}[];
extern const std::size_t ${ARG_ARRAY}_count;
const cdm::EmbeddedText ${ARG_ARRAY}[] = {
${entries}};
const std::size_t ${ARG_ARRAY}_count = sizeof(${ARG_ARRAY}) / sizeof(${ARG_ARRAY}[0]);
}  // namespace ${ARG_NAMESPACE}
")
  set_source_files_properties(${ARG_OUT} PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
endfunction()
