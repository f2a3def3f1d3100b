// Binary reader/writer for replay checkpoints (see binary_io.h).
#include "replay/binary_io.h"

namespace mdqn::replay {

BinaryWriter::BinaryWriter(const std::string& path) : path_(path), out_(path, std::ios::binary | std::ios::trunc) {
  if (!out_) throw std::runtime_error("cannot open replay checkpoint for writing: " + path);
}

void BinaryWriter::str(const std::string& s) {
  pod<uint64_t>(s.size());
  raw(s.data(), s.size());
}

void BinaryWriter::raw(const void* data, size_t bytes) {
  out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
}

void BinaryWriter::close() {
  out_.flush();
  if (!out_) throw std::runtime_error("write failed for replay checkpoint " + path_ + " (disk full?)");
  out_.close();
}

BinaryReader::BinaryReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw std::runtime_error("cannot open replay checkpoint: " + path);
}

std::string BinaryReader::str(const char* what) {
  const auto n = pod<uint64_t>(what);
  if (n > (uint64_t(1) << 32)) throw std::runtime_error("replay checkpoint " + path_ + ": " + what + " is corrupt");
  std::string s(static_cast<size_t>(n), '\0');
  raw(s.data(), s.size(), what);
  return s;
}

void BinaryReader::raw(void* data, size_t bytes, const char* what) {
  in_.read(static_cast<char*>(data), static_cast<std::streamsize>(bytes));
  if (static_cast<size_t>(in_.gcount()) != bytes)
    throw std::runtime_error("replay checkpoint " + path_ + " is truncated while reading " + what);
}

}  // namespace mdqn::replay
