# One GoogleTest executable per part: tests/<part>/*.cpp become test_<part>, labelled "unit"
# unless the folder's tests.cmake says otherwise. A folder may add its own ctest entries (Python
# cross-checks, integration runs) in tests/<part>/tests.cmake, included after the executable exists.
include(GoogleTest)
set(RIGDRIVE_TEST_DATA_DIR ${PROJECT_SOURCE_DIR}/tests/data)
find_program(RIGDRIVE_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

# The parts depend one way (src/CMakeLists.txt): no part includes a part above it, relative includes
# included (cmake/CheckPartIncludes.cmake).
add_test(NAME part_includes COMMAND ${CMAKE_COMMAND} -DTABLE=${PROJECT_BINARY_DIR}/part-table.cmake
  -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/cmake/CheckPartIncludes.cmake)
set_tests_properties(part_includes PROPERTIES LABELS unit)

file(GLOB test_parts LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(part_dir IN LISTS test_parts)
  if(NOT IS_DIRECTORY ${part_dir})
    continue()
  endif()
  get_filename_component(part ${part_dir} NAME)
  if(part STREQUAL "vm" OR part STREQUAL "data" OR part STREQUAL "support")
    continue()
  endif()
  file(GLOB part_sources CONFIGURE_DEPENDS ${part_dir}/*.cpp)
  # One naming rule, so a test is found by the name of what it tests.
  foreach(source IN LISTS part_sources)
    get_filename_component(source_name ${source} NAME)
    if(NOT source_name MATCHES "^test_")
      message(FATAL_ERROR "${source}: test files are named test_<thing>.cpp")
    endif()
  endforeach()
  if(part_sources)
    set(target test_${part})
    add_executable(${target} ${part_sources})
    target_link_libraries(${target} PRIVATE rigdrive::rigdrive rigdrive_options GTest::gtest GTest::gtest_main GTest::gmock)
    # src/ for the tests of a part's private pieces (e.g. svr/bias_set.hpp).
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support ${PROJECT_SOURCE_DIR}/src)
    target_compile_definitions(${target} PRIVATE
      RIGDRIVE_TEST_DATA_DIR="${RIGDRIVE_TEST_DATA_DIR}"
      RIGDRIVE_SYSTEM_PYTHON="${RIGDRIVE_SYSTEM_PYTHON}"
      RIGDRIVE_TEST_SCRIPTS_DIR="${part_dir}"
      RIGDRIVE_BINARY_DIR="${PROJECT_BINARY_DIR}"
      RIGDRIVE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set(RIGDRIVE_TEST_LABELS unit)
    set(RIGDRIVE_TEST_TIMEOUT 300)
    if(EXISTS ${part_dir}/tests.cmake)
      include(${part_dir}/tests.cmake)
    endif()
    # Each test process gets its own TempDir(): see support/own-tmpdir.
    set_property(TARGET ${target} PROPERTY CROSSCOMPILING_EMULATOR ${CMAKE_CURRENT_SOURCE_DIR}/support/own-tmpdir)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60
      PROPERTIES LABELS "${RIGDRIVE_TEST_LABELS}" TIMEOUT ${RIGDRIVE_TEST_TIMEOUT})
  elseif(EXISTS ${part_dir}/tests.cmake)
    include(${part_dir}/tests.cmake)
  endif()
endforeach()
