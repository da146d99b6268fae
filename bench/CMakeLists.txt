# Benchmarks: bench/*.cpp each become bench_<name>, plain programs that time and print their
# figures (docs/performance.md), never run by ctest.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE rigdrive::rigdrive rigdrive_options)
  # tests/support holds what a benchmark and a test both need (generated drives, resident memory),
  # one copy for both; a test never includes bench/.
  target_include_directories(bench_${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
endforeach()
