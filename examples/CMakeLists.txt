# Shared helpers of the example drivers (examples/common/*.h).
include_directories(${CMAKE_CURRENT_SOURCE_DIR}/common)

# Example drivers; each writes its CSV/PNG output into the directory given by --output-dir.
add_subdirectory(01_drop_test)
add_subdirectory(03_rotating_drum)
add_subdirectory(04_c_plugin)
add_subdirectory(05_shaken_box)
add_subdirectory(10_conveyor_belt)
add_subdirectory(11_plate_impact)
add_subdirectory(13_transfer_point)
