# One GoogleTest executable per source file under tests/<module>/, named <module>_<file>, linked to
# the module's library and discovered by CTest. Every discovered test carries the label <module>,
# so `ctest -L dem` (or coupling, app, fem_plugin) runs one module's tests. Shared test helpers
# live in tests/common/ (e.g. common/unique_dir.h: a directory of its own for a test's files).
find_package(GTest REQUIRED)
include(GoogleTest)

function(demfem_add_tests module library)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${module}_${name} ${src})
    target_link_libraries(${module}_${name} PRIVATE ${library} GTest::gtest_main demfem_warnings)
    target_include_directories(${module}_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    gtest_discover_tests(${module}_${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES TIMEOUT 300 LABELS ${module})
  endforeach()
endfunction()

demfem_add_tests(dem demfem::dem)
demfem_add_tests(coupling demfem::coupling)
demfem_add_tests(calibration demfem::calibration)
add_subdirectory(fem_plugin)
demfem_add_tests(app demfem::app)
add_subdirectory(app_coupled)
add_subdirectory(parallel)

add_subdirectory(install)
