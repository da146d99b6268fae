#pragma once
// Private to the library (its parts include it by relative path; toml++ stays out of the public
// headers). The one load of a configuration file: the text read and parsed, every failure a
// ConfigFileError naming the file (and the line of a syntax error). Reading its keys is
// config/section.hpp's.

#include "rigdrive/config/config_file_error.hpp"

#include <toml++/toml.h>

#include <string>

namespace rigdrive::config {

struct TomlFile {
  std::string origin;  // the path, or the name the caller gives text from elsewhere
  std::string text;    // as read (a campaign keeps its file's text beside its plays)
  toml::table root;
};

// A missing or unreadable file, or one that is not a regular file, is "path: cannot open ...".
TomlFile load_toml_file(const std::string& path);
// A syntax error is "origin:line: what".
TomlFile parse_toml_text(const std::string& text, const std::string& origin);

}  // namespace rigdrive::config
