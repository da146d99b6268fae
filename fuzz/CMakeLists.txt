# libFuzzer harnesses: fuzz/fuzz_*.cpp each become a fuzzer. Configure with CXX=clang++
# -DRIGDRIVE_FUZZ=ON; scripts/fuzz runs them for a bounded time.
#
# The fuzzers link a small library of just the parts they exercise (file formats and the time
# history), compiled with the fuzzer's instrumentation, so the fuzz build in CI does not
# recompile the whole numeric core with clang and sanitizers.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "RIGDRIVE_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
endif()
file(GLOB fuzz_lib_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/io/*.cpp)
list(APPEND fuzz_lib_sources ${PROJECT_SOURCE_DIR}/src/signal/time_history.cpp)
add_library(rigdrive_fuzz_formats STATIC ${fuzz_lib_sources})
target_include_directories(rigdrive_fuzz_formats PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(rigdrive_fuzz_formats PUBLIC Eigen3::Eigen)
target_compile_options(rigdrive_fuzz_formats PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
target_link_options(rigdrive_fuzz_formats PUBLIC -fsanitize=address,undefined)
file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS fuzz_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE rigdrive_fuzz_formats)
endforeach()
