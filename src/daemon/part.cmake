# daemon/: systemd notification uses libsystemd (libsystemd-dev). Its TOML file is read through
# config/ (toml++ comes from there).
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
target_link_libraries(rigdrive_daemon PRIVATE PkgConfig::LIBSYSTEMD)
