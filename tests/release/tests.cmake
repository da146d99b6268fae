# The release test (tests/release/run-release-test): the built .deb installed in a VM with
# systemd as PID 1. It needs a package, so ctest knows it only when the build is configured with
# the package's path:
#   cmake -B BUILD -DRIGDRIVE_RELEASE_DEB=/path/rigdrive_0.1.0_amd64.deb
#   ctest --test-dir BUILD -L release --output-on-failure
# (tests/CMakeLists.txt includes this file for a test folder without .cpp files.)
set(RIGDRIVE_RELEASE_DEB "" CACHE FILEPATH "Debian package for the release test (ctest -L release)")
if(RIGDRIVE_RELEASE_DEB)
  add_test(NAME release COMMAND ${PROJECT_SOURCE_DIR}/tests/release/run-release-test ${RIGDRIVE_RELEASE_DEB})
  # The script gives up after 40 min itself; ctest's timeout is the backstop.
  set_tests_properties(release PROPERTIES LABELS release TIMEOUT 2700 RUN_SERIAL TRUE)
endif()
