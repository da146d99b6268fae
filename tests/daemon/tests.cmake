# The real-time guarantee test (zero overruns, zero losses in realtime pacing at 204.8 Hz under
# SCHED_FIFO) is DISABLED_ in the unit run: on a shared machine with a CPU quota even SCHED_FIFO
# threads are throttled. Run it on a quiet machine or the rig PC with `ctest -L rt`.
add_test(NAME daemon.realtime_zero_overruns
  COMMAND test_daemon --gtest_also_run_disabled_tests --gtest_filter=RealtimePlayback.DISABLED_ZeroOverrunsZeroLossesAt204Hz)
set_tests_properties(daemon.realtime_zero_overruns PROPERTIES LABELS rt TIMEOUT 120)
# The signal tests run the rigdrived binary, the answer tests the rigdrive CLI.
add_dependencies(test_daemon rigdrived rigdrive-cli)
