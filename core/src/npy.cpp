#include "phasebench/core/npy.h"

#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/error.h"

namespace phasebench {
namespace {
const char* descr(NpyType t) {
  switch (t) {
    case NpyType::U8: return "|u1";
    case NpyType::U16: return "<u2";
    case NpyType::I32: return "<i4";
    case NpyType::F32: return "<f4";
    case NpyType::F64: return "<f8";
  }
  return "";
}
static_assert(sizeof(float) == 4, "float must be IEEE single");
}  // namespace

std::size_t NpyArray::element_size() const {
  switch (type) {
    case NpyType::U8: return 1;
    case NpyType::U16: return 2;
    case NpyType::I32:
    case NpyType::F32: return 4;
    case NpyType::F64: return 8;
  }
  return 0;
}
std::size_t NpyArray::count() const {
  return std::accumulate(shape.begin(), shape.end(), std::size_t(1),
                         [](std::size_t a, std::int64_t b) { return a * std::size_t(b); });
}

template <class T>
NpyArray make_npy(NpyType type, std::vector<std::int64_t> shape, const std::vector<T>& values) {
  NpyArray a;
  a.type = type;
  a.shape = std::move(shape);
  if (sizeof(T) != a.element_size()) throw Error("make_npy: element type does not match");
  if (values.size() != a.count()) throw Error("make_npy: value count does not match the shape");
  a.bytes.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(a.bytes.data(), values.data(), a.bytes.size());  // x86-64: little endian
  return a;
}
template NpyArray make_npy(NpyType, std::vector<std::int64_t>, const std::vector<std::uint8_t>&);
template NpyArray make_npy(NpyType, std::vector<std::int64_t>, const std::vector<std::uint16_t>&);
template NpyArray make_npy(NpyType, std::vector<std::int64_t>, const std::vector<std::int32_t>&);
template NpyArray make_npy(NpyType, std::vector<std::int64_t>, const std::vector<float>&);
template NpyArray make_npy(NpyType, std::vector<std::int64_t>, const std::vector<double>&);

void write_npy(const std::filesystem::path& path, const NpyArray& a) {
  std::ostringstream h;
  h << "{'descr': '" << descr(a.type) << "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < a.shape.size(); ++i) h << a.shape[i] << (a.shape.size() == 1 || i + 1 < a.shape.size() ? "," : "") << (i + 1 < a.shape.size() ? " " : "");
  h << "), }";
  std::string header = h.str();
  const std::size_t total = 10 + header.size() + 1;
  header.append((64 - total % 64) % 64, ' ');
  header.push_back('\n');
  std::string out = "\x93NUMPY";
  out.push_back('\x01');
  out.push_back('\x00');
  const std::uint16_t hl = std::uint16_t(header.size());
  out.push_back(char(hl & 0xff));
  out.push_back(char(hl >> 8));
  out += header;
  out.append(reinterpret_cast<const char*>(a.bytes.data()), a.bytes.size());
  write_text_atomic(path, out);
}

NpyArray read_npy(const std::filesystem::path& path) {
  const std::string s = read_text_file(path);
  auto bad = [&](const std::string& why) { return UsageError("npy " + path.string() + ": " + why); };
  if (s.size() < 10 || s.compare(0, 6, "\x93NUMPY") != 0) throw bad("not a .npy file");
  if (s[6] != 1) throw bad("only format version 1.0 is supported");
  const std::size_t hl = std::size_t((unsigned char)s[8]) | (std::size_t((unsigned char)s[9]) << 8);
  if (s.size() < 10 + hl) throw bad("truncated header");
  const std::string header = s.substr(10, hl);
  NpyArray a;
  bool found = false;
  for (NpyType t : {NpyType::U8, NpyType::U16, NpyType::I32, NpyType::F32, NpyType::F64})
    if (header.find(std::string("'descr': '") + descr(t) + "'") != std::string::npos) {
      a.type = t;
      found = true;
    }
  if (!found) throw bad("unsupported dtype in header " + header);
  if (header.find("'fortran_order': False") == std::string::npos) throw bad("Fortran order is not supported");
  const auto p0 = header.find("'shape': (");
  const auto p1 = header.find(')', p0);
  if (p0 == std::string::npos || p1 == std::string::npos) throw bad("no shape in header");
  std::istringstream sh(header.substr(p0 + 10, p1 - p0 - 10));
  std::string tok;
  while (std::getline(sh, tok, ',')) {
    if (tok.find_first_not_of(' ') == std::string::npos) continue;
    a.shape.push_back(std::stoll(tok));
  }
  const std::size_t need = a.count() * a.element_size();
  if (s.size() != 10 + hl + need)
    throw bad("holds " + std::to_string(s.size() - 10 - hl) + " data bytes, the shape needs " + std::to_string(need) + " (truncated?)");
  a.bytes.assign(s.begin() + std::ptrdiff_t(10 + hl), s.end());
  return a;
}

}  // namespace phasebench
