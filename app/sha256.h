// SHA-256 (FIPS 180-4), for the content hashes that decide whether a batch result is
// up to date. Self-contained, so that the app needs no crypto library.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace lw::app {

class Sha256 {
public:
  Sha256();
  void update(const void *data, std::size_t bytes);
  void update(const std::string &s) { update(s.data(), s.size()); }
  std::string hex();  // finishes the hash; lower-case, 64 digits

private:
  void block(const unsigned char *p);
  std::array<std::uint32_t, 8> h_;
  unsigned char buf_[64];
  std::size_t buffered_ = 0;
  std::uint64_t length_ = 0;  // bytes hashed
};

std::string sha256_hex(const std::string &data);

}  // namespace lw::app
