# The Ipopt reference solver of the SVR dual (svr/ipopt_solver.hpp): coinor-libipopt-dev, found
# once for svr and limits in cmake/RigdriveDependencies.cmake.
target_link_libraries(rigdrive_svr PRIVATE PkgConfig::IPOPT)

# bench_svr_smo times our solver beside LIBSVM (libsvm-dev) in the same run. bench/CMakeLists.txt
# is shared by every part, so the extra link is added here, deferred until all directories
# (bench/ included) have been processed.
function(rigdrive_svr_link_bench)
  if(TARGET bench_svr_smo)
    target_link_libraries(bench_svr_smo PRIVATE svm)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL rigdrive_svr_link_bench)
