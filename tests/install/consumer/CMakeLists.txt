# An outside project that uses an installed demfem through its package config only.
cmake_minimum_required(VERSION 3.20)
project(demfem_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(demfem REQUIRED)
message(STATUS "demfem ${demfem_VERSION} found in ${demfem_DIR}")
# the install test passes the prefix it installed into: make sure that is the demfem we found
if(DEFINED DEMFEM_EXPECTED_PREFIX)
  file(REAL_PATH "${demfem_DIR}" found_dir)
  file(REAL_PATH "${DEMFEM_EXPECTED_PREFIX}" expected_dir)
  string(FIND "${found_dir}/" "${expected_dir}/" at)
  if(NOT at EQUAL 0)
    message(FATAL_ERROR "found demfem in ${found_dir}, not under ${expected_dir}")
  endif()
endif()

add_executable(demfem_consumer main.cpp)
target_link_libraries(demfem_consumer PRIVATE demfem::dem)
