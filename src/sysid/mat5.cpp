#include "rigdrive/sysid/mat5.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace rigdrive::sysid::mat5 {

namespace {

// Data types and array classes of the level-5 format.
constexpr std::uint32_t miINT8 = 1, miUINT16 = 4, miINT32 = 5, miUINT32 = 6, miDOUBLE = 9, miMATRIX = 14;
constexpr std::uint32_t mxCHAR_CLASS = 4, mxDOUBLE_CLASS = 6;

static_assert(sizeof(double) == 8);

class Writer {
 public:
  std::vector<std::uint8_t> bytes;
  template <class T>
  void put(T v) {
    // resize + memcpy rather than insert of a local array: GCC 12 at -O3 reports a false
    // -Wstringop-overflow on the vector::insert path, which -Werror turns into a failed build.
    const std::size_t at = bytes.size();
    bytes.resize(at + sizeof(T));
    std::memcpy(bytes.data() + at, &v, sizeof(T));  // the host is little-endian (x86-64, arm64): checked in encode
  }
  void pad8() {
    while (bytes.size() % 8 != 0) bytes.push_back(0);
  }
  template <class T>
  void element(std::uint32_t type, const T* data, std::size_t count) {
    put<std::uint32_t>(type);
    put<std::uint32_t>(static_cast<std::uint32_t>(count * sizeof(T)));
    for (std::size_t i = 0; i < count; ++i) put<T>(data[i]);
    pad8();
  }
};

std::size_t element_count(const std::vector<std::int32_t>& dims) {
  std::size_t n = 1;
  for (auto d : dims) n *= static_cast<std::size_t>(d);
  return n;
}

class Reader {
 public:
  Reader(std::span<const std::uint8_t> b, const std::string& name) : b_(b), name_(name) {}
  [[noreturn]] void fail(const std::string& what, std::size_t at) const {
    throw std::runtime_error(name_ + ": not a MAT file this reader understands: " + what + " at byte " +
                             std::to_string(at));
  }
  template <class T>
  T get(std::size_t at) const {
    if (at + sizeof(T) > b_.size()) fail("truncated", at);
    T v;
    std::memcpy(&v, b_.data() + at, sizeof(T));
    return v;
  }
  // An element's tag at `at`: type, byte count, where its data starts, where the next one is.
  struct Tag {
    std::uint32_t type, size;
    std::size_t data, next;
  };
  Tag tag(std::size_t at, std::size_t end) const {
    const std::uint32_t first = get<std::uint32_t>(at);
    Tag t{};
    if ((first >> 16) != 0) {  // small data element: size in the upper half, data in the tag
      t = {first & 0xffffu, first >> 16, at + 4, at + 8};
      if (t.size > 4) fail("small element larger than 4 bytes", at);
    } else {
      t.type = first;
      t.size = get<std::uint32_t>(at + 4);
      t.data = at + 8;
      t.next = t.data + ((static_cast<std::size_t>(t.size) + 7) / 8) * 8;
      if (t.type == miMATRIX) t.next = t.data + t.size;  // miMATRIX sizes include their padding
    }
    if (t.data + t.size > end || t.data + t.size > b_.size()) fail("element runs past its end", at);
    return t;
  }
  std::size_t size() const { return b_.size(); }

 private:
  std::span<const std::uint8_t> b_;
  std::string name_;
};

}  // namespace

Variable Variable::scalar(std::string name, double value) { return array(std::move(name), {1, 1}, {value}); }

Variable Variable::array(std::string name, std::vector<std::int32_t> dims, std::vector<double> data) {
  if (dims.size() < 2) dims.resize(2, 1);
  if (element_count(dims) != data.size()) throw std::invalid_argument("mat5: " + name + ": dimensions and data differ");
  Variable v;
  v.name = std::move(name);
  v.dims = std::move(dims);
  v.real = std::move(data);
  return v;
}

Variable Variable::text(std::string name, const std::string& value) { return text_rows(std::move(name), {value}); }

Variable Variable::text_rows(std::string name, const std::vector<std::string>& rows) {
  std::size_t cols = 0;
  for (const auto& r : rows) cols = std::max(cols, r.size());
  Variable v;
  v.name = std::move(name);
  v.kind = Kind::Char;
  v.dims = {static_cast<std::int32_t>(rows.size()), static_cast<std::int32_t>(cols)};
  v.chars.assign(rows.size() * cols, u' ');
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < rows[i].size(); ++j) {
      v.chars[j * rows.size() + i] = static_cast<char16_t>(static_cast<unsigned char>(rows[i][j]));
    }
  }
  return v;
}

std::vector<std::string> Variable::as_rows() const {
  if (kind != Kind::Char || dims.size() != 2) throw std::runtime_error("mat5: " + name + " is not a char matrix");
  const auto rows = static_cast<std::size_t>(dims[0]), cols = static_cast<std::size_t>(dims[1]);
  std::vector<std::string> out(rows);
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < cols; ++j) {
      const char16_t c = chars[j * rows + i];
      out[i].push_back(c < 128 ? static_cast<char>(c) : '?');
    }
    while (!out[i].empty() && out[i].back() == ' ') out[i].pop_back();
  }
  return out;
}

std::string Variable::as_text() const {
  const auto rows = as_rows();
  return rows.empty() ? std::string() : rows.front();
}

std::vector<std::uint8_t> encode(const std::vector<Variable>& variables, const std::string& description) {
  const std::uint16_t probe = 1;
  std::uint8_t low = 0;
  std::memcpy(&low, &probe, 1);
  if (low != 1) throw std::logic_error("mat5: the writer assumes a little-endian host");
  Writer w;
  std::string head = "MATLAB 5.0 MAT-file, " + description;
  head.resize(116, ' ');
  w.bytes.assign(head.begin(), head.end());
  for (int i = 0; i < 8; ++i) w.bytes.push_back(0);  // no subsystem data
  w.put<std::uint16_t>(0x0100);
  w.bytes.push_back('I');
  w.bytes.push_back('M');
  for (const Variable& v : variables) {
    Writer body;
    const std::uint32_t flags[2] = {v.kind == Variable::Kind::Char ? mxCHAR_CLASS : mxDOUBLE_CLASS, 0};
    body.element<std::uint32_t>(miUINT32, flags, 2);
    body.element<std::int32_t>(miINT32, v.dims.data(), v.dims.size());
    body.element<std::int8_t>(miINT8, reinterpret_cast<const std::int8_t*>(v.name.data()), v.name.size());
    if (v.kind == Variable::Kind::Char) {
      body.element<std::uint16_t>(miUINT16, reinterpret_cast<const std::uint16_t*>(v.chars.data()), v.chars.size());
    } else {
      body.element<double>(miDOUBLE, v.real.data(), v.real.size());
    }
    w.put<std::uint32_t>(miMATRIX);
    w.put<std::uint32_t>(static_cast<std::uint32_t>(body.bytes.size()));
    w.bytes.insert(w.bytes.end(), body.bytes.begin(), body.bytes.end());
  }
  return w.bytes;
}

std::vector<Variable> decode(std::span<const std::uint8_t> bytes, const std::string& name) {
  Reader rd(bytes, name);
  if (bytes.size() < 128) rd.fail("shorter than the 128-byte header", 0);
  if (bytes[126] != 'I' || bytes[127] != 'M') rd.fail("not little-endian level 5 (endian indicator)", 126);
  if (rd.get<std::uint16_t>(124) != 0x0100) rd.fail("version is not 0x0100", 124);
  std::vector<Variable> out;
  std::size_t at = 128;
  while (at + 8 <= bytes.size()) {
    const auto m = rd.tag(at, bytes.size());
    if (m.type != miMATRIX) rd.fail("element type " + std::to_string(m.type) + " (compressed?) instead of miMATRIX", at);
    const std::size_t end = m.data + m.size;
    Variable v;
    auto flags = rd.tag(m.data, end);
    if (flags.type != miUINT32 || flags.size != 8) rd.fail("bad array flags", m.data);
    const std::uint32_t f0 = rd.get<std::uint32_t>(flags.data);
    const std::uint32_t cls = f0 & 0xffu;
    if (f0 & 0x0800u) rd.fail("complex arrays are not supported", flags.data);
    if (cls != mxDOUBLE_CLASS && cls != mxCHAR_CLASS) rd.fail("array class " + std::to_string(cls), flags.data);
    v.kind = cls == mxCHAR_CLASS ? Variable::Kind::Char : Variable::Kind::Double;
    auto dims = rd.tag(flags.next, end);
    if (dims.type != miINT32 || dims.size < 8 || dims.size % 4 != 0) rd.fail("bad dimensions", flags.next);
    for (std::size_t i = 0; i < dims.size / 4; ++i) {
      const std::int32_t d = rd.get<std::int32_t>(dims.data + 4 * i);
      if (d < 0) rd.fail("negative dimension", dims.data + 4 * i);
      v.dims.push_back(d);
    }
    auto nm = rd.tag(dims.next, end);
    if (nm.type != miINT8) rd.fail("bad name", dims.next);
    v.name.assign(reinterpret_cast<const char*>(bytes.data() + nm.data), nm.size);
    const std::size_t count = element_count(v.dims);
    auto data = rd.tag(nm.next, end);
    if (v.kind == Variable::Kind::Double) {
      if (data.type != miDOUBLE || data.size != count * 8) rd.fail(v.name + ": data is not " + std::to_string(count) + " doubles", nm.next);
      v.real.resize(count);
      if (count) std::memcpy(v.real.data(), bytes.data() + data.data, count * 8);
    } else {
      if (data.type != miUINT16 || data.size != count * 2) rd.fail(v.name + ": char data is not UINT16", nm.next);
      v.chars.resize(count);
      if (count) std::memcpy(v.chars.data(), bytes.data() + data.data, count * 2);
    }
    out.push_back(std::move(v));
    at = end;
  }
  return out;
}

}  // namespace rigdrive::sysid::mat5
