# A stream of steel spheres on a clamped aluminium plate: a scene file (plate.prm) run by
# `demfem run`; plate_report.py makes the momentum check and the plot from its outputs.
# Its speed against error study (issue 6 §4): the scene of plate_scene.h over a sweep of steps.
add_executable(plate_sweep plate_sweep.cpp)
target_link_libraries(plate_sweep PRIVATE demfem::fem_plugin demfem::app demfem_warnings)
if(DEMFEM_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  add_test(NAME example_plate_smoke
    COMMAND $<TARGET_FILE:demfem> run ${CMAKE_CURRENT_SOURCE_DIR}/plate.prm --quiet
            --end-time 0.003 --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output)
  set_tests_properties(example_plate_smoke PROPERTIES TIMEOUT 300 LABELS example
    FIXTURES_SETUP plate_output)
  if(Python3_FOUND)
    # the momentum the first sphere lost equals the impulse handed to the plate
    add_test(NAME example_plate_report
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/plate_report.py
              ${CMAKE_CURRENT_BINARY_DIR}/test-output)
    set_tests_properties(example_plate_report PROPERTIES TIMEOUT 120 LABELS example
      FIXTURES_REQUIRED plate_output
      PASS_REGULAR_EXPRESSION "relative difference ([0-9.]+e-1[0-9]|0.0e\\+00)")
  endif()
  add_test(NAME example_plate_sweep
    COMMAND plate_sweep --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output-sweep --quick)
  set_tests_properties(example_plate_sweep PROPERTIES TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "verdict: cheapest setting"
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
  # out-of-range options are refused with the range, never truncated or overflowed
  add_test(NAME example_plate_sweep_too_many_spheres
    COMMAND plate_sweep --spheres 4294967297 --output-dir ${CMAKE_CURRENT_BINARY_DIR}/unused)
  set_tests_properties(example_plate_sweep_too_many_spheres PROPERTIES TIMEOUT 60 LABELS example
    PASS_REGULAR_EXPRESSION "--spheres 4294967297: out of range; valid: --spheres <= 100000")
  add_test(NAME example_plate_sweep_huge_duration
    COMMAND plate_sweep --duration 1e300 --output-dir ${CMAKE_CURRENT_BINARY_DIR}/unused)
  set_tests_properties(example_plate_sweep_huge_duration PROPERTIES TIMEOUT 60 LABELS example
    PASS_REGULAR_EXPRESSION "--duration 1e\\+300: out of range; valid: 0 < --duration <= 10 s")
endif()
