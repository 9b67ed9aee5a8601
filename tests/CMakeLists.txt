# One GoogleTest executable per source file under tests/<module>/, discovered by CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE demfem_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dem/*.cpp)
foreach(src IN LISTS demfem_test_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(test_${name} ${src})
  target_link_libraries(test_${name} PRIVATE demfem::dem GTest::gtest_main demfem_warnings)
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

file(GLOB_RECURSE demfem_coupling_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/coupling/*.cpp)
foreach(src IN LISTS demfem_coupling_test_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(test_${name} ${src})
  target_link_libraries(test_${name} PRIVATE demfem::coupling GTest::gtest_main demfem_warnings)
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

add_subdirectory(install)
