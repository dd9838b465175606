# Every external dependency of CDM, found once. All come from Debian 12 packages
# (cmake/setup.sh installs them); a CUDA LibTorch 2.x is picked up instead of
# Debian's CPU LibTorch when CMAKE_PREFIX_PATH or Torch_DIR points at it.

find_package(Torch REQUIRED)
find_package(mujoco REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
# Videos (experiments/video): MuJoCo's renderer on an EGL context, Cairo for the classic tasks.
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_path(CDM_CAIRO_INCLUDE_DIR cairo.h PATH_SUFFIXES cairo REQUIRED)
find_library(CDM_CAIRO_LIBRARY NAMES cairo REQUIRED)

# jemalloc: glibc malloc unmaps every large tensor buffer (docs: PERFORMANCE.md).
find_library(CDM_JEMALLOC_LIBRARY NAMES jemalloc)
if(CDM_JEMALLOC_LIBRARY)
  message(STATUS "CDM: jemalloc found: ${CDM_JEMALLOC_LIBRARY}")
else()
  message(STATUS "CDM: jemalloc not found; programs fall back to tuned glibc malloc")
endif()

# oneDNN's sgemm for the layers' matrix products on the CPU (cdm/nn/gemm.h): Debian's LibTorch
# already loads libdnnl; libdnnl-dev adds its header. Without it the products stay LibTorch's.
find_path(CDM_ONEDNN_INCLUDE_DIR oneapi/dnnl/dnnl.h)
find_library(CDM_ONEDNN_LIBRARY NAMES dnnl)
if(CDM_ONEDNN_INCLUDE_DIR AND CDM_ONEDNN_LIBRARY)
  message(STATUS "CDM: oneDNN found: ${CDM_ONEDNN_LIBRARY}")
else()
  message(STATUS "CDM: oneDNN not found; the layers' products use LibTorch's BLAS")
endif()

if(CDM_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(CDM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

message(STATUS "CDM: LibTorch ${Torch_VERSION} at ${Torch_DIR}")
