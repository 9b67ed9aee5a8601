# A stream of steel spheres on a clamped aluminium plate: DEM + the deal.II solid, coupled.
add_executable(plate_impact plate_impact.cpp)
target_link_libraries(plate_impact PRIVATE demfem::fem_plugin demfem::app demfem_warnings)
# Its speed against error study (issue 6 §4): the scene of plate_scene.h over a sweep of steps.
add_executable(plate_sweep plate_sweep.cpp)
target_link_libraries(plate_sweep PRIVATE demfem::fem_plugin demfem::app demfem_warnings)
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_plate_impact
    COMMAND plate_impact --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output
            --duration 0.0015 --spheres 2)
  set_tests_properties(example_plate_impact PROPERTIES TIMEOUT 300 LABELS example
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  add_test(NAME example_plate_sweep
    COMMAND plate_sweep --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output-sweep --quick)
  set_tests_properties(example_plate_sweep PROPERTIES TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "verdict: cheapest setting"
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
