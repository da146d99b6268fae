# Warning and sanitizer flags, carried by an INTERFACE target so every rigdrive target (library,
# apps, tests, benchmarks) compiles the same way without repeating flags.
add_library(rigdrive_options INTERFACE)
target_compile_options(rigdrive_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
if(RIGDRIVE_WERROR)
  target_compile_options(rigdrive_options INTERFACE -Werror)
endif()
if(RIGDRIVE_SANITIZE)
  target_compile_options(rigdrive_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(rigdrive_options INTERFACE -fsanitize=address,undefined)
endif()
