cmake_minimum_required(VERSION 3.20)
project(demfem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DEMFEM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DEMFEM_BUILD_BENCHMARKS "Build Google Benchmark kernels and scene benchmarks" ON)
option(DEMFEM_BUILD_EXAMPLES "Build the example drivers" ON)

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Warnings for project code only (third-party headers are included as SYSTEM by their targets).
add_library(demfem_warnings INTERFACE)
target_compile_options(demfem_warnings INTERFACE -Wall -Wextra -Wpedantic)

add_subdirectory(dem)
add_subdirectory(coupling)

# deal.II is for fem_plugin/ and app/ only (arrows: app -> fem_plugin -> coupling -> dem).
include(cmake/demfem_dealii.cmake)
# TODO(issues 3, 5): the guards go once both folders have landed.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fem_plugin/CMakeLists.txt)
  add_subdirectory(fem_plugin)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()

if(DEMFEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEMFEM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(DEMFEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# --- package config so that an outside project can find_package(demfem) ---
include(CMakePackageConfigHelpers)
install(EXPORT demfemTargets NAMESPACE demfem:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demfem)
configure_package_config_file(cmake/demfemConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/demfemConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demfem)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/demfemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/demfemConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/demfemConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/demfem)
