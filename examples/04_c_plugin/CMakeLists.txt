# A structure written in C (a rigid plate on a spring) coupled through coupling/c_api.h.
enable_language(C)
add_executable(c_plugin c_plugin.c)
set_target_properties(c_plugin PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(c_plugin PRIVATE demfem::coupling demfem_warnings m)

# The C program links and runs, and the settled plate carries the particles' weight (0.1 %).
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_c_plugin COMMAND c_plugin --end-time 1.0)
  set_tests_properties(example_c_plugin PROPERTIES TIMEOUT 120 LABELS example)
endif()
