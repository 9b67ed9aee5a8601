# demfem::calibration — the parameter identification of the reference paper: response surfaces
# over two contact parameters, their iso-lines, the intersection of two experiments and the valley
# of equally good pairs, and the measurement routines of the virtual experiments (drum, pile,
# hopper, biaxial test, direct shear). Depends on demfem::dem (its vector types and errors) and Eigen only; fitting and
# plotting stay out of dem/.
add_library(demfem_calibration
  src/response_surface.cpp
  src/identification.cpp
  src/measurements.cpp
  src/biaxial.cpp
  src/shear.cpp
)
add_library(demfem::calibration ALIAS demfem_calibration)
set_target_properties(demfem_calibration PROPERTIES EXPORT_NAME calibration
                      OUTPUT_NAME demfem_calibration)
target_include_directories(demfem_calibration PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(demfem_calibration PUBLIC demfem::dem
                      PRIVATE $<BUILD_INTERFACE:demfem_warnings>)
target_compile_options(demfem_calibration PRIVATE $<$<CONFIG:Release>:-O3>)

install(TARGETS demfem_calibration EXPORT demfemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/calibration DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
