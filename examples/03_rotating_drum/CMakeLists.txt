# A horizontal rotating drum (an STL mesh wall written and read back by the driver): the dynamic
# angle of repose of a bed of ~1500 spheres in the rolling regime.
add_executable(rotating_drum rotating_drum.cpp)
target_link_libraries(rotating_drum PRIVATE demfem::dem demfem_warnings)

# Smoke test: 300 particles, settling and 0.05 revolutions; the driver writes all its files.
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_rotating_drum
    COMMAND rotating_drum --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output
            --revolutions 0.05 --particles 300)
  set_tests_properties(example_rotating_drum PROPERTIES TIMEOUT 60 LABELS example)
endif()
