# The Ipopt reference solver of the SVR dual (svr/ipopt_solver.hpp): coinor-libipopt-dev.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
target_link_libraries(rigdrive PRIVATE PkgConfig::IPOPT)
