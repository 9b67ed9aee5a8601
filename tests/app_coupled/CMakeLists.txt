# Coupled scenes through the scene language: a Structure section read, checked and run by the
# app (app::check_scene, app::run_scene) as `demfem` does. Each test_*.cpp becomes
# app_coupled_<file>, linked with the plugin tests' main (it starts MPI); test_*_mpi.cpp files
# run on 2 ranks (mpiexec). Label: app.
find_package(MPI REQUIRED COMPONENTS CXX)
set(root_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS sources)
  get_filename_component(name ${src} NAME_WE)
  set(target app_coupled_${name})
  add_executable(${target} ${src} $<TARGET_OBJECTS:fem_plugin_test_main>)
  target_link_libraries(${target} PRIVATE demfem::app demfem::fem_plugin GTest::gtest
                                          demfem_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  if(name MATCHES "_mpi$")
    # every rank runs the scene, as `mpirun -np 2 demfem run` does
    add_test(NAME ${target}_2_ranks
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --allow-run-as-root
                     --oversubscribe $<TARGET_FILE:${target}>)
    set_tests_properties(${target}_2_ranks PROPERTIES ENVIRONMENT "${root_env}" TIMEOUT 300
                         PROCESSORS 2 LABELS app)
  else()
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 ENVIRONMENT "${root_env}" LABELS app)
  endif()
endforeach()
# GCC 12 reports -Wrestrict on inlined std::string concatenation (a false positive, GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    target_compile_options(app_coupled_${name} PRIVATE -Wno-restrict)
  endforeach()
endif()
