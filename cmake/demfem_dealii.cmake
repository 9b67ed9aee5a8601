# deal.II (with Trilinos, MPI and p4est) for the targets that need it: fem_plugin/ and app/.
# dem/ and coupling/ never link this target, so they stay free of deal.II headers.
#
# deal.II's own DEAL_II_SETUP_TARGET() sets whole-target flags (-std=c++17, -O2, ...); this
# INTERFACE target takes only what a consumer needs — the release library, its include directories
# (as SYSTEM, so deal.II's headers do not trip our warnings) and its definitions — and keeps the
# project's C++20 and warning flags.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)
include(${DEAL_II_TARGET_CONFIG})
foreach(feature TRILINOS MPI P4EST)
  if(NOT DEAL_II_WITH_${feature})
    message(FATAL_ERROR "demfem needs deal.II configured with ${feature} (DEAL_II_WITH_${feature})")
  endif()
endforeach()
add_library(demfem_dealii INTERFACE)
target_link_libraries(demfem_dealii INTERFACE ${DEAL_II_TARGET_RELEASE})
target_include_directories(demfem_dealii SYSTEM INTERFACE ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(demfem_dealii INTERFACE ${DEAL_II_USER_DEFINITIONS}
                                                  ${DEAL_II_USER_DEFINITIONS_RELEASE})
# deal.II's headers use std::iterator and other constructs C++20 deprecates.
target_compile_options(demfem_dealii INTERFACE -Wno-deprecated-declarations)
