# demfem::fem_plugin — the deal.II (+ Trilinos, MPI, p4est) implementation of the coupling's
# StructurePlugin: explicit elastodynamics of belts, plates and walls. deal.II stays PRIVATE: the
# public header includes only <mpi.h>, coupling/ and dem/, so users of the plugin compile fast.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(demfem_fem_plugin
  src/explicit_solid.cc
  src/hex_elastic_kernel.cpp
  src/mpi_world.cc
)
add_library(demfem::fem_plugin ALIAS demfem_fem_plugin)
set_target_properties(demfem_fem_plugin PROPERTIES EXPORT_NAME fem_plugin OUTPUT_NAME demfem_fem_plugin)
target_include_directories(demfem_fem_plugin PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(demfem_fem_plugin
  PUBLIC demfem::coupling MPI::MPI_CXX
  PRIVATE $<BUILD_INTERFACE:demfem_dealii> $<BUILD_INTERFACE:demfem_warnings>)

# Not installed yet: the exported target would need deal.II found through demfemConfig.cmake.
