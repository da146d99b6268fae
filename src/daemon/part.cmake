# daemon/: the configuration file is TOML (toml++, libtomlplusplus-dev, header-only but found by
# pkg-config); systemd notification uses libsystemd (libsystemd-dev).
target_link_libraries(rigdrive PRIVATE PkgConfig::TOMLPP)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(rigdrive PRIVATE PkgConfig::LIBSYSTEMD)
