# libFuzzer targets for the two readers of user input, built only with
# -DDEMFEM_BUILD_FUZZERS=ON and clang (not in CI); scripts/fuzz configures, builds and runs them.
#
# The sources under test are compiled into each fuzzer, so that they carry libFuzzer's coverage
# instrumentation and AddressSanitizer/UBSan checks; deal.II and dem/ are linked uninstrumented.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DEMFEM_BUILD_FUZZERS=ON needs clang (libFuzzer), not "
                      "${CMAKE_CXX_COMPILER_ID}: configure with -DCMAKE_CXX_COMPILER=clang++ "
                      "(scripts/fuzz does)")
endif()

set(demfem_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
set(app_src ${PROJECT_SOURCE_DIR}/app/src)

function(demfem_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/app/include)
  target_compile_options(${name} PRIVATE ${demfem_fuzz_flags})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE demfem_warnings)
endfunction()

# The keyword reader needs no deal.II: tokenizer, reader, conversion and the error type.
demfem_add_fuzzer(fuzz_keyword_deck fuzz_keyword_deck.cpp ${app_src}/keyword_cards.cpp
                  ${app_src}/keyword_deck.cpp ${app_src}/keyword_scene.cpp
                  ${app_src}/input_error.cpp)
# keyword_scene.cpp asks dem/ for the time-step error map (dem::fraction_accuracy)
target_link_libraries(fuzz_keyword_deck PRIVATE demfem::dem)

# The scene reader (app engineer's read_scene_text, deal.II ParameterHandler inside).
demfem_add_fuzzer(fuzz_scene_file fuzz_scene_file.cpp ${app_src}/scene_file.cpp
                  ${app_src}/scene.cpp ${app_src}/input_error.cpp)
target_link_libraries(fuzz_scene_file PRIVATE demfem::dem demfem_dealii)
