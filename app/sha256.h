// SHA-256, for the content hashes that decide whether a batch result is up to date: OpenSSL's
// libcrypto (EVP), behind a small class that keeps OpenSSL's types out of the app's headers.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX

namespace lw::app {

class Sha256 {
public:
  Sha256();
  void update(const void *data, std::size_t bytes);
  void update(const std::string &s) { update(s.data(), s.size()); }
  std::string hex();  // finishes the hash; lower-case, 64 digits

private:
  struct Free {
    void operator()(evp_md_ctx_st *ctx) const;
  };
  std::unique_ptr<evp_md_ctx_st, Free> ctx_;
};

std::string sha256_hex(const std::string &data);

}  // namespace lw::app
