# The belt conveyor is a scene file (conveyor.prm) run by `demfem run`; conveyor_report.py turns
# its generic outputs into the steady-state figures and the PNG plots.
if(DEMFEM_BUILD_TESTS)
  find_package(Python3 COMPONENTS Interpreter)
  set(here ${CMAKE_CURRENT_SOURCE_DIR})
  set(out ${CMAKE_CURRENT_BINARY_DIR}/test-output)
  # a shortened run of the default scene: the belt settles, the first gravel lands; then the
  # report reads its outputs and draws the plots
  add_test(NAME example_conveyor_smoke
    COMMAND $<TARGET_FILE:demfem> run ${here}/conveyor.prm --quiet --end-time 0.4 --output-dir ${out})
  set_tests_properties(example_conveyor_smoke PROPERTIES TIMEOUT 300 LABELS example
    FIXTURES_SETUP conveyor_output)
  if(Python3_FOUND)
    add_test(NAME example_conveyor_report
      COMMAND ${Python3_EXECUTABLE} ${here}/conveyor_report.py ${here}/conveyor.prm ${out})
    set_tests_properties(example_conveyor_report PROPERTIES TIMEOUT 120 LABELS example
      FIXTURES_REQUIRED conveyor_output
      PASS_REGULAR_EXPRESSION "span 2 \\(x = 1.00 .. 2.00 m, free length 0.90 m\\): sag [0-9.]+ mm")
  endif()
  # `demfem check` of the coupled scene: dofs, the steps, the sub-steps
  add_test(NAME example_conveyor_check
    COMMAND $<TARGET_FILE:demfem> check ${here}/conveyor.prm)
  set_tests_properties(example_conveyor_check PROPERTIES TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "structure        'belt' \\(deformable\\): 180 cells of Q2, 7623 dofs")
  # the troughed variant: the belt generator's 35-degree trough on roll supports; a short run
  # (the belt settles, the first gravel lands) and the report, which reads the generator's
  # geometry and idler stations from the scene
  set(out_troughed ${CMAKE_CURRENT_BINARY_DIR}/test-output-troughed)
  add_test(NAME example_conveyor_troughed_smoke
    COMMAND $<TARGET_FILE:demfem> run ${here}/conveyor_troughed.prm --quiet --end-time 0.35
            --output-dir ${out_troughed})
  set_tests_properties(example_conveyor_troughed_smoke PROPERTIES TIMEOUT 300 LABELS example
    FIXTURES_SETUP conveyor_troughed_output)
  if(Python3_FOUND)
    add_test(NAME example_conveyor_troughed_report
      COMMAND ${Python3_EXECUTABLE} ${here}/conveyor_report.py ${here}/conveyor_troughed.prm
              ${out_troughed})
    set_tests_properties(example_conveyor_troughed_report PROPERTIES TIMEOUT 120 LABELS example
      FIXTURES_REQUIRED conveyor_troughed_output
      PASS_REGULAR_EXPRESSION "span 2 \\(x = 1.00 .. 2.00 m, free length 0.90 m\\): sag [0-9.]+ mm")
  endif()
  add_test(NAME example_conveyor_troughed_check
    COMMAND $<TARGET_FILE:demfem> check ${here}/conveyor_troughed.prm)
  set_tests_properties(example_conveyor_troughed_check PROPERTIES TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "mass scaling     added thickness mass 15: stable step [0-9.e+-]+ s against [0-9.e+-]+ s without \\(x3\\.9")
  # a bad scene file is refused with its file, line, entry and range, and exit status 1
  add_test(NAME example_conveyor_bad_input
    COMMAND sh -c "$<TARGET_FILE:demfem> check ${here}/tests/bad_pretension.prm; test $? -eq 1")
  set_tests_properties(example_conveyor_bad_input PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "bad_pretension.prm:5: Structure 1/Material/Pretension = -5: out of range; valid: 0 <= Pretension")
  add_test(NAME example_conveyor_misspelt_entry
    COMMAND sh -c "$<TARGET_FILE:demfem> check ${here}/tests/misspelt_entry.prm; test $? -eq 1")
  set_tests_properties(example_conveyor_misspelt_entry PROPERTIES LABELS example
    PASS_REGULAR_EXPRESSION "misspelt_entry.prm:3: Structure 1/Nmae = belt: unknown entry in this section; valid: .*Name")
endif()
