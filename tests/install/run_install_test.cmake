# cmake -P script behind the install_consumer test (see CMakeLists.txt next to it).
# Inputs: DEMFEM_BUILD_DIR, CONSUMER_SOURCE_DIR, WORK_DIR, CONFIG (may be empty), GENERATOR,
# CXX_COMPILER.
cmake_minimum_required(VERSION 3.20)
foreach(var DEMFEM_BUILD_DIR CONSUMER_SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT ${var})
    message(FATAL_ERROR "run_install_test.cmake: ${var} is not set")
  endif()
endforeach()
if(NOT CONFIG)
  set(CONFIG Release)
endif()

set(prefix ${WORK_DIR}/prefix)
set(build ${WORK_DIR}/consumer-build)
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run step)
  message(STATUS "install test: ${step}: ${ARGN}")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "install test: ${step} failed (${rc}); files kept in ${WORK_DIR}")
  endif()
endfunction()

run("install" ${CMAKE_COMMAND} --install ${DEMFEM_BUILD_DIR} --prefix ${prefix} --config ${CONFIG})
set(compiler_arg)
if(CXX_COMPILER)
  set(compiler_arg -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
run("configure consumer" ${CMAKE_COMMAND} -S ${CONSUMER_SOURCE_DIR} -B ${build} -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=${CONFIG} -DCMAKE_PREFIX_PATH=${prefix} -DDEMFEM_EXPECTED_PREFIX=${prefix} ${compiler_arg})
run("build consumer" ${CMAKE_COMMAND} --build ${build} --config ${CONFIG})

# the executable sits in the build dir (single-config) or in build/<config> (multi-config)
find_program(consumer NAMES demfem_consumer PATHS ${build} ${build}/${CONFIG} NO_DEFAULT_PATH)
if(NOT consumer)
  message(FATAL_ERROR "install test: demfem_consumer was not built in ${build}")
endif()
run("run consumer" ${consumer})
message(STATUS "install test: passed")
