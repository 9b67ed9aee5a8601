# The belt conveyor: gravel poured onto a deformable, pretensioned FE belt running over idlers.
# conveyor_parameters.cc is the only translation unit here that includes deal.II (ParameterHandler).
add_executable(conveyor_belt conveyor_belt.cpp conveyor_parameters.cc)
target_link_libraries(conveyor_belt PRIVATE demfem::fem_plugin demfem::app demfem_dealii
                                            demfem_warnings)
if(DEMFEM_BUILD_TESTS)
  set(conveyor_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  # a shortened run of the default scene: the belt settles, the first gravel lands
  add_test(NAME example_conveyor_belt_smoke
    COMMAND conveyor_belt ${CMAKE_CURRENT_SOURCE_DIR}/conveyor.prm --quiet --end-time 0.4
            --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output)
  set_tests_properties(example_conveyor_belt_smoke PROPERTIES TIMEOUT 300 LABELS example
    ENVIRONMENT "${conveyor_env}")
  # the same on 2 MPI ranks (belt distributed, DEM on every rank, rank 0 writing)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_test(NAME example_conveyor_belt_smoke_2_ranks
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --allow-run-as-root --oversubscribe
            $<TARGET_FILE:conveyor_belt> ${CMAKE_CURRENT_SOURCE_DIR}/conveyor.prm --quiet
            --end-time 0.35 --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output-2-ranks)
  set_tests_properties(example_conveyor_belt_smoke_2_ranks PROPERTIES TIMEOUT 300 LABELS example
    PROCESSORS 2 ENVIRONMENT "${conveyor_env}"
    PASS_REGULAR_EXPRESSION "written: .*conveyor.csv")
  # a bad scene file is refused with its file, line, entry and range, and exit status 1
  add_test(NAME example_conveyor_belt_bad_input
    COMMAND sh -c "$<TARGET_FILE:conveyor_belt> ${CMAKE_CURRENT_SOURCE_DIR}/tests/bad_pretension.prm --quiet; test $? -eq 1")
  set_tests_properties(example_conveyor_belt_bad_input PROPERTIES LABELS example
    ENVIRONMENT "${conveyor_env}"
    PASS_REGULAR_EXPRESSION "bad_pretension.prm:5: Belt/Pretension = -5: out of range; valid: 0 <= Pretension \\[N\\]")
endif()
# GCC 12 reports -Wrestrict on inlined std::string concatenation (a false positive, GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(conveyor_belt PRIVATE -Wno-restrict)
endif()
if(DEMFEM_BUILD_TESTS)
  # a misspelt entry is refused (not skipped), with its line
  add_test(NAME example_conveyor_belt_misspelt_entry
    COMMAND sh -c "$<TARGET_FILE:conveyor_belt> ${CMAKE_CURRENT_SOURCE_DIR}/tests/misspelt_entry.prm --quiet; test $? -eq 1")
  set_tests_properties(example_conveyor_belt_misspelt_entry PROPERTIES LABELS example
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
    PASS_REGULAR_EXPRESSION "misspelt_entry.prm: Line <3> of file <[^>]*>: No entry with name <Lenght>")
endif()
