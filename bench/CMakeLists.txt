# Benchmarks (Google Benchmark) and side-by-side comparisons; figures go to docs/benchmarks.md.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE partasm_train_torch benchmark::benchmark nlohmann_json::nlohmann_json)
endforeach()
