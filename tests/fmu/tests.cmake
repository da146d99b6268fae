# The test FMUs, built and zipped with the tests: the plants of rigdrive-sim behind the FMI 2.0
# co-simulation entry points (plant_fmu/plant_fmu.cpp), each with its model description, and the
# bad ones the importer must refuse with a clear error. Written to tests/fmus/<name>.fmu in the
# build tree; RIGDRIVE_TEST_FMU_DIR tells the tests (fmu, campaign, cli, vcan) where.
set(RIGDRIVE_TEST_FMU_DIR ${PROJECT_BINARY_DIR}/tests/fmus)
set(plant_fmu_dir ${CMAKE_CURRENT_LIST_DIR}/plant_fmu)

# A shared library binaries/linux64/<identifier>.so from plant_fmu.cpp, with `defines`.
function(rigdrive_fmu_binary identifier)
  add_library(fmu_${identifier} MODULE ${plant_fmu_dir}/plant_fmu.cpp)
  target_compile_definitions(fmu_${identifier} PRIVATE ${ARGN})
  target_link_libraries(fmu_${identifier} PRIVATE rigdrive::rigdrive rigdrive_options)
  set_target_properties(fmu_${identifier} PROPERTIES PREFIX "" OUTPUT_NAME ${identifier} SUFFIX ".so"
    LIBRARY_OUTPUT_DIRECTORY ${RIGDRIVE_TEST_FMU_DIR}/binaries/${identifier})
endfunction()

# <name>.fmu: modelDescription.xml from `xml`, and the binary `identifier` unless it is NONE.
function(rigdrive_test_fmu name xml identifier)
  set(stage ${RIGDRIVE_TEST_FMU_DIR}/${name})
  set(fmu ${RIGDRIVE_TEST_FMU_DIR}/${name}.fmu)
  set(commands COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage} ${fmu}
               COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}
               COMMAND ${CMAKE_COMMAND} -E copy ${plant_fmu_dir}/${xml} ${stage}/modelDescription.xml)
  set(entries modelDescription.xml)
  set(depends ${plant_fmu_dir}/${xml})
  if(NOT identifier STREQUAL "NONE")
    list(APPEND commands COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/binaries/linux64
                         COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:fmu_${identifier}> ${stage}/binaries/linux64/)
    list(APPEND entries binaries)
    list(APPEND depends fmu_${identifier})
  endif()
  add_custom_command(OUTPUT ${fmu} ${commands}
    COMMAND ${CMAKE_COMMAND} -E chdir ${stage} ${CMAKE_COMMAND} -E tar cf ${fmu} --format=zip ${entries}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DEPENDS ${depends} VERBATIM
    COMMENT "Packaging the test FMU ${name}.fmu")
  set_property(GLOBAL APPEND PROPERTY RIGDRIVE_TEST_FMUS ${fmu})
endfunction()

rigdrive_fmu_binary(rigdrive_trailer)
rigdrive_fmu_binary(rigdrive_corners RIGDRIVE_FMU_CORNERS)
rigdrive_fmu_binary(rigdrive_trailer_failing RIGDRIVE_FMU_FAIL_AT_STEP=100)
rigdrive_fmu_binary(rigdrive_trailer_no_reset RIGDRIVE_FMU_NO_RESET)

rigdrive_test_fmu(trailer trailer.xml rigdrive_trailer)
rigdrive_test_fmu(corners corners.xml rigdrive_corners)
rigdrive_test_fmu(trailer_failing trailer_failing.xml rigdrive_trailer_failing)
rigdrive_test_fmu(trailer_no_reset trailer_no_reset.xml rigdrive_trailer_no_reset)
rigdrive_test_fmu(trailer_model_exchange trailer_model_exchange.xml NONE)
rigdrive_test_fmu(trailer_no_binary trailer.xml NONE)
rigdrive_test_fmu(trailer_misnamed trailer_misnamed.xml rigdrive_trailer)
rigdrive_test_fmu(trailer_mistyped trailer_mistyped.xml rigdrive_trailer)

get_property(test_fmus GLOBAL PROPERTY RIGDRIVE_TEST_FMUS)
add_custom_target(test_fmus DEPENDS ${test_fmus})
foreach(t test_fmu test_campaign test_cli test_vcan)
  if(TARGET ${t})
    add_dependencies(${t} test_fmus)
    target_compile_definitions(${t} PRIVATE RIGDRIVE_TEST_FMU_DIR="${RIGDRIVE_TEST_FMU_DIR}")
  endif()
endforeach()
