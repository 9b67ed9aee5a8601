# A closed, tilted, shaken box of mesh walls with 2000 particles for 1e5 steps: none may leave.
add_executable(shaken_box shaken_box.cpp)
target_link_libraries(shaken_box PRIVATE demfem::coupling demfem_warnings)

# Smoke test at reduced length (the full 1e5 steps take longer than a unit test should); the
# full run is `shaken_box` with its defaults, see README.md.
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_shaken_box
    COMMAND shaken_box --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output --steps 10000)
  set_tests_properties(example_shaken_box PROPERTIES TIMEOUT 300 LABELS example)
endif()
