# The vcan-labelled tests (tests/vm/test_vcan.cpp) need a kernel with SocketCAN. Their binary is
# built here (tests/CMakeLists.txt skips the vm folder) and is NOT registered with ctest directly:
# the one ctest entry "vcan" runs tests/vm/run-vcan-tests, which runs the binary where vcan0
# exists and in QEMU (Debian's kernel, vcan module) everywhere else, and fails, saying why, when
# neither is possible.
add_executable(test_vcan ${PROJECT_SOURCE_DIR}/tests/vm/test_vcan.cpp)
target_link_libraries(test_vcan PRIVATE rigdrive::rigdrive rigdrive_options GTest::gtest GTest::gtest_main)
target_include_directories(test_vcan PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_vcan PRIVATE
  RIGDRIVE_BINARY_DIR="${PROJECT_BINARY_DIR}"
  RIGDRIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(test_vcan PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests/vm)
add_test(NAME vcan COMMAND ${PROJECT_SOURCE_DIR}/tests/vm/run-vcan-tests ${PROJECT_BINARY_DIR})
set_tests_properties(vcan PROPERTIES LABELS vcan TIMEOUT 1500)
