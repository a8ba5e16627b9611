#include "sha256.h"

#include <openssl/evp.h>

#include <stdexcept>

namespace lw::app {

namespace {

// An OpenSSL call that failed is out of memory or a broken library, not bad input.
void check(int ok, const char *what) {
  if (ok != 1) throw std::runtime_error(std::string("SHA-256: OpenSSL's ") + what + " failed");
}

}  // namespace

void Sha256::Free::operator()(evp_md_ctx_st *ctx) const { EVP_MD_CTX_free(ctx); }

Sha256::Sha256() : ctx_(EVP_MD_CTX_new()) {
  if (!ctx_) throw std::runtime_error("SHA-256: OpenSSL's EVP_MD_CTX_new failed");
  check(EVP_DigestInit_ex(ctx_.get(), EVP_sha256(), nullptr), "EVP_DigestInit_ex");
}

void Sha256::update(const void *data, std::size_t bytes) {
  if (bytes) check(EVP_DigestUpdate(ctx_.get(), data, bytes), "EVP_DigestUpdate");
}

std::string Sha256::hex() {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  check(EVP_DigestFinal_ex(ctx_.get(), digest, &n), "EVP_DigestFinal_ex");
  static const char kDigits[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < n; ++i) out += {kDigits[digest[i] >> 4], kDigits[digest[i] & 15]};
  return out;
}

std::string sha256_hex(const std::string &data) {
  Sha256 h;
  h.update(data);
  return h.hex();
}

}  // namespace lw::app
