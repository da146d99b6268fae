# sysid/: the identification's Cholesky solve calls LAPACK's dpotrf/dpocon/dpotrs from OpenBLAS
# when the library is found (Debian: libopenblas-serial-dev, the single-threaded build, so the
# solve stays on one core like the rest of the identification; libopenblas-dev works too).
# Without it the library falls back to Eigen's LLT, several times slower on CPUs with AVX2 (see
# cholesky.hpp and bench_sysid_inverse_fir).
# Found as /usr/lib/<triplet>/libopenblas.so, the alternatives' link, not in its openblas-*/
# folder: that folder also holds libblas.so.3 and liblapack.so.3, and an RPATH to it would
# hide the system's selection from every other part. No include directory either (cholesky.cpp
# declares the three routines itself), so no other source's compile line changes.
find_library(RIGDRIVE_SYSID_OPENBLAS_LIBRARY NAMES openblas)
if(RIGDRIVE_SYSID_OPENBLAS_LIBRARY)
  target_link_libraries(rigdrive_sysid PRIVATE ${RIGDRIVE_SYSID_OPENBLAS_LIBRARY})
  set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/cholesky.cpp APPEND PROPERTY COMPILE_DEFINITIONS RIGDRIVE_SYSID_LAPACK)
  message(STATUS "sysid: Cholesky solve through OpenBLAS (${RIGDRIVE_SYSID_OPENBLAS_LIBRARY})")
else()
  message(STATUS "sysid: OpenBLAS not found (libopenblas-serial-dev), Cholesky solve through Eigen")
endif()
