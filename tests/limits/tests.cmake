# The `rigdrive drive` CLI tests run the built program as a rig engineer would.
add_dependencies(test_limits rigdrive-cli)
