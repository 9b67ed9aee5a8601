# Figure 6 of the LS-DYNA DEM paper: a sphere dropped from 1 m onto a fixed sphere, NDAMP = 0 ... 1.
add_executable(drop_test drop_test.cpp)
target_link_libraries(drop_test PRIVATE demfem::dem demfem_warnings)

# Smoke test: the driver runs through the first bounce and writes its files.
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_drop_test
    COMMAND drop_test --output-dir ${CMAKE_CURRENT_BINARY_DIR}/test-output --end-time 0.6)
  set_tests_properties(example_drop_test PROPERTIES TIMEOUT 300 LABELS example)
endif()
