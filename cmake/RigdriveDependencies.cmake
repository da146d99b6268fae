# Every dependency is a Debian package; scripts/install-deps installs them all. The packages of
# one part only are found in its src/<part>/part.cmake.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# Ipopt (coinor-libipopt-dev): two parts use it, svr (the reference solver of the SVR dual) and
# limits (the limit-constrained drive); found here once, linked by each.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
if(RIGDRIVE_TESTS)
  find_package(GTest REQUIRED)
endif()
