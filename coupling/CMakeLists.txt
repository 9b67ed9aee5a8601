# demfem::coupling — the FEM-agnostic coupling layer: the structure plugin API (C++ and C), load
# mapping, prescribed-motion surfaces and the staggered explicit scheme. Depends on demfem::dem only.
add_library(demfem_coupling
  src/load_mapping.cpp
  src/prescribed_motion_plugin.cpp
  src/coupled_stable_step.cpp
  src/c_api.cpp
  src/staggered_scheme.cpp
)
add_library(demfem::coupling ALIAS demfem_coupling)
set_target_properties(demfem_coupling PROPERTIES EXPORT_NAME coupling OUTPUT_NAME demfem_coupling)
target_include_directories(demfem_coupling PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(demfem_coupling PUBLIC demfem::dem PRIVATE $<BUILD_INTERFACE:demfem_warnings>)
target_compile_options(demfem_coupling PRIVATE $<$<CONFIG:Release>:-O3>)

install(TARGETS demfem_coupling EXPORT demfemTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/coupling DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
