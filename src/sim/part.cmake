# sim/ reads its configuration files with toml++ (libtomlplusplus-dev), in src/sim/sim_config.cpp only.
target_link_libraries(rigdrive PRIVATE PkgConfig::TOMLPP)
