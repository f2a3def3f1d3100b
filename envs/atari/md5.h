#pragma once
// MD5 (RFC 1321) of a file or a byte string, to verify ROM images (ALE identifies a game by its md5).
#include <cstddef>
#include <cstdint>
#include <string>

namespace mdqn::envs::atari {

/// Lower-case hex MD5 of `size` bytes at `data`.
std::string md5_hex(const uint8_t* data, std::size_t size);

/// Lower-case hex MD5 of a whole file; throws std::runtime_error naming the path if it cannot be read.
std::string md5_file_hex(const std::string& path);

}  // namespace mdqn::envs::atari
