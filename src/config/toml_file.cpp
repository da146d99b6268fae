#include "toml_file.hpp"

#include "rigdrive/io/atomic_file.hpp"
#include "rigdrive/io/file_error.hpp"

#include <sstream>

namespace rigdrive::config {

TomlFile load_toml_file(const std::string& path) {
  std::string text;
  try {
    text = io::read_file_bytes(path);
  } catch (const io::FileError& e) {
    throw ConfigFileError(e.what());
  }
  return parse_toml_text(text, path);
}

TomlFile parse_toml_text(const std::string& text, const std::string& origin) {
  try {
    return TomlFile{origin, text, toml::parse(text, origin)};
  } catch (const toml::parse_error& e) {
    std::ostringstream out;
    out << origin << ":" << e.source().begin.line << ": " << e.description();
    throw ConfigFileError(out.str());
  }
}

}  // namespace rigdrive::config
