# Example drivers; each writes its CSV/PNG output into the directory given by --output-dir.
add_subdirectory(01_drop_test)
