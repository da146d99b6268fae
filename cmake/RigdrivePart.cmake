# rigdrive_part(NAME [DEPENDS part...]): the part src/NAME as the static library rigdrive_NAME
# (alias rigdrive::NAME), linked PUBLIC to the parts it builds on.
#
# A part sees the headers of its own folder (include/rigdrive/NAME) and of the parts it depends on,
# nothing else: each part's include directory is a view in the build tree that holds only
# rigdrive/NAME (a link to include/rigdrive/NAME), and the views reach other parts through
# target_link_libraries. An include of a part the table below does not allow fails to compile.
# Includes by relative path (`"../sysid/mat5_fields.hpp"`, a part's private header used by the
# parts above it) bypass the views; the ctest `part_includes` (cmake/CheckPartIncludes.cmake) checks
# those, and every other include, against the same table.
#
# Extra packages are linked by the caller after the call (target_link_libraries(rigdrive_NAME ...)),
# each by the one part that uses it.
set(RIGDRIVE_PART_VIEWS ${PROJECT_BINARY_DIR}/part-includes)
set_property(GLOBAL PROPERTY RIGDRIVE_PARTS "")

function(rigdrive_part name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "DEPENDS")
  foreach(dep IN LISTS arg_DEPENDS)
    if(NOT TARGET rigdrive_${dep})
      message(FATAL_ERROR "rigdrive_part(${name}): depends on '${dep}', which is not a part yet "
                          "(parts are declared bottom-up in src/CMakeLists.txt)")
    endif()
  endforeach()
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(rigdrive_${name} STATIC ${sources})
  add_library(rigdrive::${name} ALIAS rigdrive_${name})

  set(view ${RIGDRIVE_PART_VIEWS}/${name})
  file(MAKE_DIRECTORY ${view}/rigdrive)
  set(headers ${PROJECT_SOURCE_DIR}/include/rigdrive/${name})
  set(link ${view}/rigdrive/${name})
  set(current "")
  if(IS_SYMLINK ${link})
    file(READ_SYMLINK ${link} current)
  endif()
  # Made once: a link made anew on every configure would make ninja rebuild every object below it.
  if(IS_DIRECTORY ${headers} AND NOT current STREQUAL headers)
    file(CREATE_LINK ${headers} ${link} SYMBOLIC)
  endif()
  target_include_directories(rigdrive_${name} PUBLIC $<BUILD_INTERFACE:${view}>)

  list(TRANSFORM arg_DEPENDS PREPEND rigdrive_ OUTPUT_VARIABLE dep_targets)
  target_link_libraries(rigdrive_${name} PUBLIC ${dep_targets} PRIVATE rigdrive_options)
  target_compile_definitions(rigdrive_${name} PRIVATE RIGDRIVE_VERSION="${PROJECT_VERSION}")
  set_target_properties(rigdrive_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)

  set_property(GLOBAL APPEND PROPERTY RIGDRIVE_PARTS ${name})
  set_property(GLOBAL PROPERTY RIGDRIVE_PART_DEPENDS_${name} ${arg_DEPENDS})
endfunction()

# Writes the dependency table (each part and every part it may include, direct or not) for the
# ctest part_includes.
function(rigdrive_write_part_table file)
  get_property(parts GLOBAL PROPERTY RIGDRIVE_PARTS)
  set(text "set(RIGDRIVE_PARTS ${parts})\n")
  foreach(part IN LISTS parts)
    set(reach)
    set(todo ${part})
    while(todo)
      list(POP_FRONT todo p)
      if(NOT p IN_LIST reach)
        list(APPEND reach ${p})
        get_property(deps GLOBAL PROPERTY RIGDRIVE_PART_DEPENDS_${p})
        list(APPEND todo ${deps})
      endif()
    endwhile()
    string(APPEND text "set(RIGDRIVE_PART_REACH_${part} ${reach})\n")
  endforeach()
  file(WRITE ${file} "${text}")
endfunction()
