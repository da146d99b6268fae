# The ctest part_includes: every #include of a rigdrive header in src/<part> and
# include/rigdrive/<part> names a part that <part> may depend on (itself or a part below it, the
# table written by rigdrive_write_part_table from the rigdrive_part() calls). The build refuses
# `rigdrive/<part>/...` includes of other parts already; this also catches the relative ones
# (`"../sysid/mat5_fields.hpp"`), which no include path stops.
#   cmake -DTABLE=build/part-table.cmake -DSOURCE_DIR=. -P cmake/CheckPartIncludes.cmake
cmake_minimum_required(VERSION 3.25)
include(${TABLE})
set(failures 0)
foreach(part IN LISTS RIGDRIVE_PARTS)
  file(GLOB files ${SOURCE_DIR}/src/${part}/*.cpp ${SOURCE_DIR}/src/${part}/*.hpp
                  ${SOURCE_DIR}/include/rigdrive/${part}/*.hpp)
  foreach(file IN LISTS files)
    file(STRINGS ${file} includes REGEX "^[ \t]*#[ \t]*include")
    foreach(line IN LISTS includes)
      # Two tests, not one OR: if() evaluates both sides, and the failing match clears CMAKE_MATCH_1.
      set(target "")
      if(line MATCHES "[<\"]rigdrive/([a-z]+)/")
        set(target ${CMAKE_MATCH_1})
      elseif(line MATCHES "\"\\.\\./([a-z]+)/")
        set(target ${CMAKE_MATCH_1})
      endif()
      if(target)
        if(target IN_LIST RIGDRIVE_PARTS AND NOT target IN_LIST RIGDRIVE_PART_REACH_${part})
          file(RELATIVE_PATH where ${SOURCE_DIR} ${file})
          message(SEND_ERROR "${where}: '${line}': part ${part} may include only ${RIGDRIVE_PART_REACH_${part}}")
          math(EXPR failures "${failures} + 1")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()
if(failures GREATER 0)
  message(FATAL_ERROR "${failures} include(s) against the direction of the parts (src/CMakeLists.txt)")
endif()
