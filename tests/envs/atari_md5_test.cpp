// The md5 used to verify ROMs, against the RFC 1321 appendix A.5 test suite.
#include <catch2/catch.hpp>

#include <string>

#include "envs/atari/md5.h"

namespace {
std::string md5_of(const std::string& s) {
  return mdqn::envs::atari::md5_hex(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}
}  // namespace

TEST_CASE("md5_hex matches the RFC 1321 test suite", "[envs][atari][md5]") {
  CHECK(md5_of("") == "d41d8cd98f00b204e9800998ecf8427e");
  CHECK(md5_of("a") == "0cc175b9c0f1b6a831c399e269772661");
  CHECK(md5_of("abc") == "900150983cd24fb0d6963f7d28e17f72");
  CHECK(md5_of("message digest") == "f96b697d7cb7938d525a2f31aaf161d0");
  CHECK(md5_of("abcdefghijklmnopqrstuvwxyz") == "c3fcd3d76192e4007dfb496cca67e13b");
  CHECK(md5_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789") ==
        "d174ab98d277d9f5a5611c2c9f419d9f");
  // 80 bytes: the length field spills into a second padding block.
  CHECK(md5_of("12345678901234567890123456789012345678901234567890123456789012345678901234567890") ==
        "57edf4a22be3c955ac49da2e2107b67a");
}

TEST_CASE("md5_file_hex names the path of an unreadable file", "[envs][atari][md5]") {
  CHECK_THROWS_WITH(mdqn::envs::atari::md5_file_hex("/nonexistent/pong.bin"),
                    Catch::Matchers::Contains("/nonexistent/pong.bin"));
}
