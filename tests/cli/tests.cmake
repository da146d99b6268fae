# The CLI tests run the built `rigdrive` program as a user would.
add_dependencies(test_cli rigdrive-cli)
# The CLI's sentences are checked as functions too (no rig needed to see how a fault reads).
target_sources(test_cli PRIVATE ${PROJECT_SOURCE_DIR}/apps/rigdrive/play_sentence.cpp
                                ${PROJECT_SOURCE_DIR}/apps/rigdrive/status_sentence.cpp
                                ${PROJECT_SOURCE_DIR}/apps/rigdrive/fault_words.cpp)
target_include_directories(test_cli PRIVATE ${PROJECT_SOURCE_DIR}/apps/rigdrive)
