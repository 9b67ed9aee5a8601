# Two deformable belts in one scene (transfer.prm), run by `demfem run`; transfer_report.py turns
# its generic outputs into the steady-state figures and the PNG plots.
if(DEMFEM_BUILD_TESTS)
  set(here ${CMAKE_CURRENT_SOURCE_DIR})
  # `demfem check` reports both structures and their common step
  add_test(NAME example_transfer_check
    COMMAND $<TARGET_FILE:demfem> check ${here}/transfer.prm)
  set_tests_properties(example_transfer_check PROPERTIES TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "structure        'feeder' \\(deformable\\): 90 cells of Q2, 3843 dofs.*structure        'receiver' \\(deformable\\): 144 cells of Q2, 6111 dofs")
  # a shortened run: both belts settle on their rolls, the first gravel lands on the feeder
  add_test(NAME example_transfer_smoke
    COMMAND $<TARGET_FILE:demfem> run ${here}/transfer.prm --quiet --end-time 0.4
            --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output)
  set_tests_properties(example_transfer_smoke PROPERTIES TIMEOUT 300 LABELS example)
endif()
