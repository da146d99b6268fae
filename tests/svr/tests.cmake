# LIBSVM (libsvm-dev) is the independent reference for d = 1.
target_link_libraries(test_svr PRIVATE svm)
