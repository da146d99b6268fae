# The library, one static library per part (src/<part>, headers in include/rigdrive/<part>),
# declared bottom-up: a part lists the parts it builds on, and sees only their headers
# (cmake/RigdrivePart.cmake), so a lower part including a higher one fails to build.
#
#   signal, io, config                      the rig's numbers, files and configuration reading
#   rt, sysid, svr, can, fmu                 loop timing, identification, SVR, the CAN protocol, FMUs
#   sim, rig                                 the simulated rig on the bus; the rig's description
#   control, telemetry, limits, schedule     iteration, its publication, the rig's limits, durability schedules
#   link                                     the control socket's protocol, both ends share it
#   daemon, campaign                         the deployment (serves link) and the drive-file campaign
#                                            (a client of link)
#
# A part's own packages are found once in cmake/RigdriveDependencies.cmake and linked here or in
# src/<part>/part.cmake, by the one part that uses them. rigdrive::rigdrive links every part, for
# the apps, tests and benchmarks.
include(${PROJECT_SOURCE_DIR}/cmake/RigdrivePart.cmake)

rigdrive_part(signal)
target_link_libraries(rigdrive_signal PUBLIC Eigen3::Eigen)
rigdrive_part(io DEPENDS signal)
rigdrive_part(config DEPENDS io)
rigdrive_part(rt)
target_link_libraries(rigdrive_rt PUBLIC Threads::Threads)
rigdrive_part(sysid DEPENDS io signal)
rigdrive_part(svr DEPENDS io)
rigdrive_part(can DEPENDS rt signal)
target_link_libraries(rigdrive_can PUBLIC Threads::Threads)
rigdrive_part(fmu DEPENDS signal)
rigdrive_part(rig DEPENDS can config signal)
rigdrive_part(sim DEPENDS rig can config io rt signal)
rigdrive_part(control DEPENDS io signal svr sysid)
rigdrive_part(telemetry DEPENDS control)
rigdrive_part(limits DEPENDS rig io signal sysid)
rigdrive_part(schedule DEPENDS rig config io signal)
rigdrive_part(link DEPENDS rig)
rigdrive_part(daemon DEPENDS rig can io link rt schedule signal telemetry)
rigdrive_part(campaign DEPENDS rig config control fmu io limits link signal sim sysid)

file(GLOB RIGDRIVE_PART_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/part.cmake)
foreach(part_cmake IN LISTS RIGDRIVE_PART_CMAKE)
  include(${part_cmake})
endforeach()

add_library(rigdrive INTERFACE)
add_library(rigdrive::rigdrive ALIAS rigdrive)
get_property(RIGDRIVE_PARTS GLOBAL PROPERTY RIGDRIVE_PARTS)
foreach(part IN LISTS RIGDRIVE_PARTS)
  target_link_libraries(rigdrive INTERFACE rigdrive_${part})
endforeach()
target_compile_definitions(rigdrive INTERFACE RIGDRIVE_VERSION="${PROJECT_VERSION}")
rigdrive_write_part_table(${PROJECT_BINARY_DIR}/part-table.cmake)
