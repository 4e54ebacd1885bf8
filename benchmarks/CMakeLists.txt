find_package(benchmark REQUIRED)
# one program per benchmarks/*_benchmark.cc
file(GLOB TDES_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cc)
foreach(src ${TDES_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tdes::tdes benchmark::benchmark)
  tdes_set_warnings(${name})
endforeach()
