# config/: strict TOML reading for the configuration files (toml++, libtomlplusplus-dev). Its header
# (src/config/toml_reader.hpp, private to the library) includes toml++, so the parts reading a file
# through it (sim, daemon, campaign) get toml++ from here: PUBLIC, found and linked once.
target_link_libraries(rigdrive_config PUBLIC PkgConfig::TOMLPP)
