#pragma once
// NumPy .npy files (format version 1.0, little endian, C order): the array container of the
// dataset builder, chosen so Python tools read the sets with numpy.load and nothing else.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace phasebench {

enum class NpyType { U8, U16, I32, F32, F64 };

struct NpyArray {
  NpyType type = NpyType::F32;
  std::vector<std::int64_t> shape;
  std::vector<unsigned char> bytes;  // element data, little endian
  std::size_t count() const;
  std::size_t element_size() const;
  template <class T>
  const T* as() const { return reinterpret_cast<const T*>(bytes.data()); }
};

template <class T>
NpyArray make_npy(NpyType type, std::vector<std::int64_t> shape, const std::vector<T>& values);

// Written atomically. Throws Error on I/O failure.
void write_npy(const std::filesystem::path& path, const NpyArray& a);
// Throws UsageError on a missing, truncated or unsupported file.
NpyArray read_npy(const std::filesystem::path& path);

}  // namespace phasebench
