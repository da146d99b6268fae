# limits/: the drive solve through the forward model factors its banded normal equations with
# SuiteSparse CHOLMOD (libsuitesparse-dev; Debian ships no pkg-config file for it, hence
# find_path/find_library), and the limit-constrained drive is solved by Ipopt (coinor-libipopt-dev,
# found once for limits and svr in cmake/RigdriveDependencies.cmake).
find_path(RIGDRIVE_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(RIGDRIVE_CHOLMOD_LIBRARY cholmod REQUIRED)
target_include_directories(rigdrive_limits SYSTEM PRIVATE ${RIGDRIVE_CHOLMOD_INCLUDE_DIR})
target_link_libraries(rigdrive_limits PRIVATE ${RIGDRIVE_CHOLMOD_LIBRARY} PkgConfig::IPOPT)
