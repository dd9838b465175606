# A project of its own that uses the installed CDM framework:
#
#   cmake --install build --prefix /opt/cdm            # in the CDM tree
#   cmake -S experiments/examples/custom_env -B /tmp/custom -DCMAKE_PREFIX_PATH=/opt/cdm
#   cmake --build /tmp/custom && /tmp/custom/custom_env runs/point_mass 3000
cmake_minimum_required(VERSION 3.22)
project(cdm_custom_env LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(cdm REQUIRED)
add_executable(custom_env main.cpp point_mass.cpp)
target_link_libraries(custom_env PRIVATE cdm::cdm)
