# Tests of demfem::parallel (issue 16). Each test_*.cpp becomes parallel_<file>, linked with a main
# that starts MPI, and runs under mpiexec on 1, 2, 3 and 4 ranks (oversubscribed on a 2-core
# machine). Label: parallel.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(parallel_test_main OBJECT mpi_gtest_main.cpp)
target_link_libraries(parallel_test_main PRIVATE MPI::MPI_CXX GTest::gtest)

# mpi_yield_when_idle: a rank waiting in a collective yields its core instead of polling; with
# up to 4 ranks on 2 cores (and other tests beside them) polling ranks starve the ones that have
# work (the decomposed stepper's 3-rank test: 46 s polling, 14 s yielding, on a loaded machine).
set(root_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
    OMPI_MCA_mpi_yield_when_idle=1)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS sources)
  get_filename_component(name ${src} NAME_WE)
  set(target parallel_${name})
  add_executable(${target} ${src} $<TARGET_OBJECTS:parallel_test_main>)
  target_link_libraries(${target} PRIVATE demfem::parallel GTest::gtest demfem_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  foreach(ranks 1 2 3 4)
    add_test(NAME ${target}_${ranks}_ranks
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --allow-run-as-root
                     --oversubscribe $<TARGET_FILE:${target}>)
    set_tests_properties(${target}_${ranks}_ranks PROPERTIES ENVIRONMENT "${root_env}"
                         TIMEOUT 300 PROCESSORS 2 LABELS parallel)
  endforeach()
endforeach()
