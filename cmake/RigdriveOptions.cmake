# Warning and sanitizer flags, carried by an INTERFACE target so every rigdrive target (library,
# apps, tests, benchmarks) compiles the same way without repeating flags.
add_library(rigdrive_options INTERFACE)
target_compile_options(rigdrive_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(RIGDRIVE_WERROR)
  target_compile_options(rigdrive_options INTERFACE -Werror)
  # GCC 12 at -O3 (a plain Release build) reports -Wrestrict and -Wstringop-overflow inside
  # libstdc++'s own string and vector code that was inlined into ours (GCC bugs 105329, 105651):
  # they stay warnings, so a Release build is not refused for the standard library's code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(rigdrive_options INTERFACE -Wno-error=restrict -Wno-error=stringop-overflow)
  endif()
endif()
if(RIGDRIVE_SANITIZE)
  target_compile_options(rigdrive_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(rigdrive_options INTERFACE -fsanitize=address,undefined)
endif()
