# Coupled scenes through the scene language: a Structure section read, checked and run by the
# app (app::check_scene, app::run_scene) as `demfem` does. Each test_*.cpp becomes
# app_coupled_<file>, linked with the plugin tests' main (it starts MPI). Label: app.
set(root_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS sources)
  get_filename_component(name ${src} NAME_WE)
  set(target app_coupled_${name})
  add_executable(${target} ${src} $<TARGET_OBJECTS:fem_plugin_test_main>)
  target_link_libraries(${target} PRIVATE demfem::app demfem::fem_plugin GTest::gtest
                                          demfem_warnings)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 ENVIRONMENT "${root_env}" LABELS app)
endforeach()
# GCC 12 reports -Wrestrict on inlined std::string concatenation (a false positive, GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    target_compile_options(app_coupled_${name} PRIVATE -Wno-restrict)
  endforeach()
endif()
