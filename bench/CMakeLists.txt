# Benchmarks: Google Benchmark kernels (force_kernels) and the side-by-side scene benchmark
# (settled_bed, compared against LIGGGHTS by scripts/bench-vs-liggghts).
find_package(benchmark REQUIRED)

add_executable(force_kernels force_kernels.cpp)
target_link_libraries(force_kernels PRIVATE demfem::dem benchmark::benchmark demfem_warnings)
target_compile_options(force_kernels PRIVATE $<$<CONFIG:Release>:-O3>)

add_executable(settled_bed settled_bed.cpp)
target_link_libraries(settled_bed PRIVATE demfem::dem demfem_warnings)
target_compile_options(settled_bed PRIVATE $<$<CONFIG:Release>:-O3>)

# The FE plugin's internal force: Trilinos matrix against matrix-free, on a belt mesh.
add_executable(fe_operators fe_operators.cpp)
target_link_libraries(fe_operators PRIVATE demfem::fem_plugin demfem_warnings)

# A bed on a static ~1e6-triangle STL floor against the same bed on an analytic plane, and the
# STL load time (issue #12, §4).
add_executable(mesh_floor mesh_floor.cpp)
target_link_libraries(mesh_floor PRIVATE demfem::dem demfem_warnings)
target_compile_options(mesh_floor PRIVATE $<$<CONFIG:Release>:-O3>)

# The time-step error map (README "Time step"): restitution error and gas drift against the
# critical fraction, both laws; prints the table and writes time_step_map.png with gnuplot.
add_executable(time_step_map time_step_map.cpp)
target_link_libraries(time_step_map PRIVATE demfem::dem demfem_warnings)
target_compile_options(time_step_map PRIVATE $<$<CONFIG:Release>:-O3>)

# The sphere–face geometry: closest points on quads (flat, belt-like and strongly warped) and
# triangles, and MeshWall::contacts() on quad and triangle surfaces (issue #14, issue #12 §4).
add_executable(mesh_contact mesh_contact.cpp)
target_link_libraries(mesh_contact PRIVATE demfem::dem benchmark::benchmark demfem_warnings)
target_compile_options(mesh_contact PRIVATE $<$<CONFIG:Release>:-O3>)

# settled_bed with the stepper decomposed over MPI ranks (parallel::RcbDomain, issue 16):
# mpirun -np P build/bench/settled_bed_mpi (see settled_bed.cpp's head).
add_executable(settled_bed_mpi settled_bed.cpp)
target_compile_definitions(settled_bed_mpi PRIVATE DEMFEM_BENCH_MPI)
target_link_libraries(settled_bed_mpi PRIVATE demfem::parallel demfem_warnings)
target_compile_options(settled_bed_mpi PRIVATE $<$<CONFIG:Release>:-O3>)

# The distributed DEM's bookkeeping without stepping (parallel/, issue 16): RCB, migration, ghost
# build and update; run it under mpirun (see the file's head).
add_executable(parallel_exchange parallel_exchange.cpp)
target_link_libraries(parallel_exchange PRIVATE demfem::parallel demfem_warnings)
target_compile_options(parallel_exchange PRIVATE $<$<CONFIG:Release>:-O3>)
