# limits/: the drive solve through the forward model factors its banded normal equations with
# SuiteSparse CHOLMOD (libsuitesparse-dev; Debian ships no pkg-config file for it, hence
# find_path/find_library), and the limit-constrained drive is solved by Ipopt (coinor-libipopt-dev).
find_path(RIGDRIVE_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(RIGDRIVE_CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(rigdrive SYSTEM PRIVATE ${RIGDRIVE_CHOLMOD_INCLUDE_DIR})
target_link_libraries(rigdrive PRIVATE ${RIGDRIVE_CHOLMOD_LIBRARY})
# Its own prefix: svr/part.cmake creates PkgConfig::IPOPT, and a second pkg_check_modules of the
# same prefix must not depend on which part's file is included first.
pkg_check_modules(RIGDRIVE_LIMITS_IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_link_libraries(rigdrive PRIVATE PkgConfig::RIGDRIVE_LIMITS_IPOPT)
