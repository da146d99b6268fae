# The CLI test runs the rigdrive program (schedule show).
add_dependencies(test_schedule rigdrive-cli)
