# The CLI tests run the built `rigdrive` program as a user would.
add_dependencies(test_cli rigdrive-cli)
