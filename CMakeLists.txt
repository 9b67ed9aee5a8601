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
# ccache, when the machine has it, for rebuilds (the deal.II translation units take minutes each);
# optional: nothing needs it. -DDEMFEM_USE_CCACHE=OFF, or a launcher of your own, turns it off.
option(DEMFEM_USE_CCACHE "Compile through ccache when it is installed" ON)
find_program(DEMFEM_CCACHE ccache)
if(DEMFEM_USE_CCACHE AND DEMFEM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${DEMFEM_CCACHE})
endif()
option(DEMFEM_BUILD_FUZZERS "Build the libFuzzer targets (clang only, not in CI; see scripts/fuzz)" OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)

# Warnings for project code only (third-party headers are included as SYSTEM by their targets).
add_library(demfem_warnings INTERFACE)
target_compile_options(demfem_warnings INTERFACE -Wall -Wextra -Wpedantic)

# Before the subdirectories: app/ registers an example's smoke test of its own.
if(DEMFEM_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(dem)
add_subdirectory(coupling)
add_subdirectory(calibration)
# issue 16: the DEM decomposed over MPI ranks (Zoltan RCB, migration, ghosts); no deal.II.
add_subdirectory(parallel)

# deal.II is for fem_plugin/ and app/ only (arrows: app -> fem_plugin -> coupling -> dem).
include(cmake/demfem_dealii.cmake)
add_subdirectory(fem_plugin)
add_subdirectory(app)

if(DEMFEM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(DEMFEM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(DEMFEM_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(DEMFEM_BUILD_FUZZERS)
  add_subdirectory(fuzz)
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
