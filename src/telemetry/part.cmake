# telemetry/: LCM (liblcm-dev, liblcm-bin for lcm-gen; its pkg-config file needs libglib2.0-dev).
# The message types in lcmtypes/*.lcm are generated at build time: C++ headers for the library
# (build/generated/lcmtypes/rigdrive_lcm/*.hpp), and Java classes packed into
# rigdrive-lcmtypes.jar for lcm-spy (liblcm-java, javac).
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_program(LCM_GEN lcm-gen REQUIRED)
target_link_libraries(rigdrive_telemetry PUBLIC PkgConfig::LCM Threads::Threads)

file(GLOB RIGDRIVE_LCM_TYPES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lcmtypes/*.lcm)
set(RIGDRIVE_LCM_GEN_DIR ${PROJECT_BINARY_DIR}/generated/lcmtypes)
set(RIGDRIVE_LCM_HEADERS)
foreach(lcm_file IN LISTS RIGDRIVE_LCM_TYPES)
  get_filename_component(type_name ${lcm_file} NAME_WE)
  list(APPEND RIGDRIVE_LCM_HEADERS ${RIGDRIVE_LCM_GEN_DIR}/rigdrive_lcm/${type_name}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${RIGDRIVE_LCM_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${RIGDRIVE_LCM_GEN_DIR}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${RIGDRIVE_LCM_GEN_DIR} ${RIGDRIVE_LCM_TYPES}
  DEPENDS ${RIGDRIVE_LCM_TYPES}
  COMMENT "lcm-gen: C++ types of lcmtypes/*.lcm"
  VERBATIM)
add_custom_target(rigdrive_lcmtypes_cpp DEPENDS ${RIGDRIVE_LCM_HEADERS})
add_dependencies(rigdrive_telemetry rigdrive_lcmtypes_cpp)
# SYSTEM: the generated code is LCM's, not ours; our warning flags are not its business.
target_include_directories(rigdrive_telemetry SYSTEM PUBLIC $<BUILD_INTERFACE:${RIGDRIVE_LCM_GEN_DIR}>)

# The Java jar for lcm-spy: `CLASSPATH=/usr/share/java/lcm.jar:rigdrive-lcmtypes.jar lcm-spy`.
find_program(RIGDRIVE_JAVAC javac)
find_program(RIGDRIVE_JAR jar)
find_file(RIGDRIVE_LCM_JAVA_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(RIGDRIVE_JAVAC AND RIGDRIVE_JAR AND RIGDRIVE_LCM_JAVA_JAR)
  set(java_dir ${PROJECT_BINARY_DIR}/generated/lcmtypes-java)
  set(RIGDRIVE_LCM_TYPES_JAR ${PROJECT_BINARY_DIR}/rigdrive-lcmtypes.jar)
  # Every type in lcmtypes/ goes into the jar: lcm-spy decodes only what it finds there.
  set(RIGDRIVE_LCM_JAVA_SOURCES)
  foreach(lcm_file IN LISTS RIGDRIVE_LCM_TYPES)
    get_filename_component(type_name ${lcm_file} NAME_WE)
    list(APPEND RIGDRIVE_LCM_JAVA_SOURCES ${java_dir}/src/rigdrive_lcm/${type_name}.java)
  endforeach()
  add_custom_command(
    OUTPUT ${RIGDRIVE_LCM_TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${java_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${java_dir}/src ${java_dir}/classes
    COMMAND ${LCM_GEN} --java --jpath ${java_dir}/src ${RIGDRIVE_LCM_TYPES}
    COMMAND ${RIGDRIVE_JAVAC} -nowarn -source 8 -target 8 -cp ${RIGDRIVE_LCM_JAVA_JAR} -d ${java_dir}/classes
            ${RIGDRIVE_LCM_JAVA_SOURCES}
    COMMAND ${RIGDRIVE_JAR} cf ${RIGDRIVE_LCM_TYPES_JAR} -C ${java_dir}/classes .
    DEPENDS ${RIGDRIVE_LCM_TYPES}
    COMMENT "lcm-gen + javac: rigdrive-lcmtypes.jar for lcm-spy"
    VERBATIM)
  add_custom_target(rigdrive_lcmtypes_jar ALL DEPENDS ${RIGDRIVE_LCM_TYPES_JAR})
  install(FILES ${RIGDRIVE_LCM_TYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
else()
  message(WARNING "javac, jar or /usr/share/java/lcm.jar not found: rigdrive-lcmtypes.jar (for lcm-spy) is not built")
endif()
