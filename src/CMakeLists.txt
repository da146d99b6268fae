# The library: every .cpp below src/ belongs to it. Parts live in their own folders
# (signal, io, sysid, svr, control, can, sim, rt, telemetry, daemon); a part may depend on
# its extra packages through src/<part>/part.cmake, included here if present.
file(GLOB_RECURSE RIGDRIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rigdrive ${RIGDRIVE_SOURCES})
add_library(rigdrive::rigdrive ALIAS rigdrive)
target_include_directories(rigdrive PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(rigdrive PUBLIC Eigen3::Eigen Threads::Threads PRIVATE rigdrive_options)
set_target_properties(rigdrive PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_definitions(rigdrive PUBLIC RIGDRIVE_VERSION="${PROJECT_VERSION}")

file(GLOB RIGDRIVE_PART_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/part.cmake)
foreach(part_cmake IN LISTS RIGDRIVE_PART_CMAKE)
  include(${part_cmake})
endforeach()
