#pragma once
// A small MATLAB level-5 MAT-file writer and reader (the subset the model file needs): real
// double arrays of any rank and char arrays, little-endian, uncompressed. MATLAB's load,
// scipy.io.loadmat and Octave open it without this project's code.
//
// Layout (MathWorks, "MAT-File Format", level 5): a 128-byte header (116 bytes of text, 8 bytes of
// subsystem offset, version 0x0100, endian indicator "IM"), then one miMATRIX element per
// variable: array flags (miUINT32 x 2: class, flags), dimensions (miINT32), name (miINT8), data
// (miDOUBLE, or miUINT16 for char), each sub-element padded to 8 bytes. The reader also accepts
// the "small data element" tags MATLAB itself writes for data of 4 bytes or less.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace rigdrive::sysid::mat5 {

struct Variable {
  enum class Kind { Double, Char };
  std::string name;
  Kind kind = Kind::Double;
  std::vector<std::int32_t> dims;  // MATLAB dimensions, at least 2
  std::vector<double> real;        // column-major, for Kind::Double
  std::vector<char16_t> chars;     // column-major, for Kind::Char

  static Variable scalar(std::string name, double value);
  // Column-major data with the given dimensions.
  static Variable array(std::string name, std::vector<std::int32_t> dims, std::vector<double> data);
  // A 1 x N char row (ASCII).
  static Variable text(std::string name, const std::string& value);
  // Rows padded with spaces to the longest: MATLAB's char matrix of names.
  static Variable text_rows(std::string name, const std::vector<std::string>& rows);

  std::string as_text() const;                // a 1 x N char row
  std::vector<std::string> as_rows() const;   // rows, trailing spaces removed
};

std::vector<std::uint8_t> encode(const std::vector<Variable>& variables, const std::string& description);
// Throws std::runtime_error naming `name` and the byte offset on anything outside the subset.
std::vector<Variable> decode(std::span<const std::uint8_t> bytes, const std::string& name);

}  // namespace rigdrive::sysid::mat5
