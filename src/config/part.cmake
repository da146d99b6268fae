# config/: strict TOML reading for the configuration files (toml++, libtomlplusplus-dev). Its
# private headers (src/config/toml_file.hpp, section.hpp) include toml++, so the parts reading a
# file through them (rig, sim, schedule, campaign) get toml++ from here: PUBLIC, found and linked once.
target_link_libraries(rigdrive_config PUBLIC PkgConfig::TOMLPP)
