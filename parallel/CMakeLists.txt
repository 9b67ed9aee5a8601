# demfem::parallel — the spatial decomposition of the DEM over MPI ranks (issue 16): Zoltan's
# recursive coordinate bisection, migration of particles to their owner rank, ghost particles
# within a cut-off, and reductions in a fixed order. Depends on demfem::dem, MPI and Trilinos'
# Zoltan (Debian: libtrilinos-zoltan-dev); never on deal.II.
find_package(MPI REQUIRED COMPONENTS CXX)
find_path(DEMFEM_ZOLTAN_INCLUDE_DIR zoltan.h PATH_SUFFIXES trilinos REQUIRED)
find_library(DEMFEM_ZOLTAN_LIBRARY NAMES trilinos_zoltan zoltan REQUIRED)

add_library(demfem_parallel
  src/decomposition.cpp
  src/particle_record.cpp
  src/migration.cpp
  src/ghosts.cpp
  src/reductions.cpp
  src/domain.cpp
)
add_library(demfem::parallel ALIAS demfem_parallel)
set_target_properties(demfem_parallel PROPERTIES EXPORT_NAME parallel OUTPUT_NAME demfem_parallel)
target_include_directories(demfem_parallel PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Zoltan stays out of the public headers: only the sources include zoltan.h.
target_include_directories(demfem_parallel SYSTEM PRIVATE ${DEMFEM_ZOLTAN_INCLUDE_DIR})
target_link_libraries(demfem_parallel
  PUBLIC demfem::dem MPI::MPI_CXX
  PRIVATE ${DEMFEM_ZOLTAN_LIBRARY} $<BUILD_INTERFACE:demfem_warnings>)
target_compile_options(demfem_parallel PRIVATE $<$<CONFIG:Release>:-O3>)
# Not installed yet: demfemConfig.cmake would have to find MPI and Zoltan for an outside project.
