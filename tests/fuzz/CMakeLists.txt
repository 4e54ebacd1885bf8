# libFuzzer targets (TDES_FUZZ=ON, clang only): scripts/fuzz.sh builds and runs them.
foreach(target config_fuzz checkpoint_fuzz results_csv_fuzz)
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE tdes::tdes)
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
