#pragma once
// Minimal binary (de)serialisation for replay checkpoints: little-endian PODs and vectors written to
// a file as they are in memory, read back with size checks that name what was being read.
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace mdqn::replay {

class BinaryWriter {
 public:
  /// Opens `path` for writing (truncating); std::runtime_error if it cannot.
  explicit BinaryWriter(const std::string& path);
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    raw(&v, sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod<uint64_t>(v.size());
    raw(v.data(), v.size() * sizeof(T));
  }
  void str(const std::string& s);
  void raw(const void* data, size_t bytes);
  /// Flushes and closes; std::runtime_error naming the path on a write failure.
  void close();

 private:
  std::string path_;
  std::ofstream out_;
};

class BinaryReader {
 public:
  explicit BinaryReader(const std::string& path);
  template <class T>
  T pod(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v{};
    raw(&v, sizeof(T), what);
    return v;
  }
  /// Reads a vector written by BinaryWriter::vec; its length must be `expected` (or any when < 0).
  template <class T>
  std::vector<T> vec(const char* what, int64_t expected = -1) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto n = pod<uint64_t>(what);
    if (expected >= 0 && n != static_cast<uint64_t>(expected))
      throw std::runtime_error("replay checkpoint " + path_ + ": " + what + " has " + std::to_string(n) +
                               " elements, expected " + std::to_string(expected));
    if (n > (uint64_t(1) << 40)) throw std::runtime_error("replay checkpoint " + path_ + ": " + what + " is corrupt");
    std::vector<T> v(static_cast<size_t>(n));
    raw(v.data(), v.size() * sizeof(T), what);
    return v;
  }
  std::string str(const char* what);
  void raw(void* data, size_t bytes, const char* what);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
};

}  // namespace mdqn::replay
