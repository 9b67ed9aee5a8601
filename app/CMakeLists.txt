# demfem::app — scene files, keyword import, insertion, the run loop and its outputs — and the
# `demfem` command. deal.II (ParameterHandler) is used inside src/*.cpp only: no header under
# include/app/ includes it, so tests and users of the library compile without it.
file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM app_sources ${CMAKE_CURRENT_SOURCE_DIR}/src/main.cpp)
add_library(demfem_app ${app_sources})
add_library(demfem::app ALIAS demfem_app)
target_include_directories(demfem_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# structures (app/src/structure.cpp) are fem_plugin's deal.II solids behind a deal.II-free header
target_link_libraries(demfem_app PUBLIC demfem::dem demfem::coupling demfem::calibration
                                 PRIVATE demfem::fem_plugin demfem::parallel demfem_dealii
                                         demfem_warnings)
# GCC 12 reports -Wrestrict on std::string concatenation inlined at -O2/-O3 (a false positive,
# GCC bug 105329); the code it points at is the standard library's own.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(demfem_app PRIVATE -Wno-restrict)
endif()

add_executable(demfem src/main.cpp)
target_link_libraries(demfem PRIVATE demfem_app demfem::fem_plugin demfem_warnings)
install(TARGETS demfem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Smoke test of the scene example: `demfem run` on a shortened pile (a pour onto a floor).
if(DEMFEM_BUILD_TESTS)
  add_test(NAME example_06_pile_smoke
           COMMAND demfem run ${PROJECT_SOURCE_DIR}/examples/06_pile/pile_smoke.prm --quiet
                   --output-dir ${CMAKE_CURRENT_BINARY_DIR}/example_06_pile_smoke)
  set_tests_properties(example_06_pile_smoke PROPERTIES TIMEOUT 120 LABELS example)
  add_test(NAME example_07_wet_pile_smoke
           COMMAND demfem run ${PROJECT_SOURCE_DIR}/examples/07_wet_pile/wet_pile_smoke.prm --quiet
                   --output-dir ${CMAKE_CURRENT_BINARY_DIR}/example_07_wet_pile_smoke)
  set_tests_properties(example_07_wet_pile_smoke PROPERTIES TIMEOUT 120 LABELS example)
  # the biaxial test on 300 spheres to 5 % axial strain (a few seconds; the default is biaxial.prm)
  add_test(NAME example_22_biaxial_smoke
           COMMAND demfem biaxial ${PROJECT_SOURCE_DIR}/examples/22_biaxial/biaxial_smoke.prm
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example_22_biaxial_smoke PROPERTIES TIMEOUT 60 LABELS example)
  # the direct shear test on 300 spheres at two normal stresses (a few seconds; the default is
  # shear.prm)
  add_test(NAME example_23_shear_box_smoke
           COMMAND demfem shear ${PROJECT_SOURCE_DIR}/examples/23_shear_box/shear_smoke.prm
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(example_23_shear_box_smoke PROPERTIES TIMEOUT 60 LABELS example)
endif()
