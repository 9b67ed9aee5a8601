# One GoogleTest executable per source file under tests/<module>/, named <module>_<file>, linked to
# the module's library and discovered by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

function(demfem_add_tests module library)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  foreach(src IN LISTS sources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${module}_${name} ${src})
    target_link_libraries(${module}_${name} PRIVATE ${library} GTest::gtest_main demfem_warnings)
    gtest_discover_tests(${module}_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endforeach()
endfunction()

demfem_add_tests(dem demfem::dem)
demfem_add_tests(coupling demfem::coupling)
add_subdirectory(fem_plugin)
demfem_add_tests(app demfem::app)

add_subdirectory(install)
