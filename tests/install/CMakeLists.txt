# Installs the build tree into a fresh prefix, then configures, builds and runs the outside project
# in consumer/, which only knows find_package(demfem) and demfem::dem. Everything happens in a
# directory inside this build tree that is wiped at the start of every run.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DDEMFEM_BUILD_DIR=${CMAKE_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-test
    -DCONFIG=$<CONFIG>
    -DGENERATOR=${CMAKE_GENERATOR}
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600 LABELS install)
