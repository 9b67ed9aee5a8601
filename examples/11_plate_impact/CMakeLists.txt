# A stream of steel spheres on a clamped aluminium plate: DEM + the deal.II solid, coupled.
add_executable(plate_impact plate_impact.cpp)
target_link_libraries(plate_impact PRIVATE demfem::fem_plugin demfem::app demfem_warnings)
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_plate_impact
    COMMAND plate_impact --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output
            --duration 0.0015 --spheres 2)
  set_tests_properties(example_plate_impact PROPERTIES TIMEOUT 300 LABELS example
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
