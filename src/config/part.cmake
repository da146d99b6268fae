# config/: strict TOML reading for the configuration files (toml++, libtomlplusplus-dev), private
# to the library: toml++'s headers stay out of the public API.
target_link_libraries(rigdrive PRIVATE PkgConfig::TOMLPP)
