#include "robot/operator_keys.h"

#include "core/files.h"

#include <openssl/evp.h>
#include <openssl/pem.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

namespace gw::robot {

namespace {

namespace fs = std::filesystem;

struct PkeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
struct MdCtxFree {
  void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};
struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
using Pkey = std::unique_ptr<EVP_PKEY, PkeyFree>;

std::string toHex(const unsigned char* data, std::size_t n) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    out += digits[data[i] >> 4];
    out += digits[data[i] & 15];
  }
  return out;
}

bool fromHex(const std::string& hex, std::string& out) {
  if (hex.size() % 2) return false;
  out.clear();
  auto nibble = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int hi = nibble(hex[i]), lo = nibble(hex[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out += static_cast<char>(hi * 16 + lo);
  }
  return true;
}

std::string publicKeyHex(EVP_PKEY* key) {
  unsigned char raw[32];
  std::size_t n = sizeof raw;
  if (EVP_PKEY_get_raw_public_key(key, raw, &n) != 1 || n != sizeof raw) return {};
  return toHex(raw, n);
}

bool validName(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  for (unsigned char c : name)
    if (!(std::isalnum(c) || c == '-' || c == '_' || c == '.')) return false;
  return name.front() != '.';
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(0, 1);
  return s;
}

}  // namespace

std::string defaultConfigDir() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/groundwork";
  const char* home = std::getenv("HOME");
  return std::string(home && *home ? home : ".") + "/.config/groundwork";
}

OperatorKeyFiles operatorKeyFiles(const std::string& configDir, const std::string& name) {
  return {configDir + "/operator/ed25519.pem", configDir + "/operators/" + name + ".pub"};
}

Result<std::string> createOperatorKey(const std::string& configDir, const std::string& name) {
  if (!validName(name))
    return makeError("operator name '" + name + "': use letters, digits, '-', '_' or '.' (at most 64)");
  const OperatorKeyFiles files = operatorKeyFiles(configDir, name);
  std::error_code ec;
  if (fs::exists(files.privateKey, ec))
    return makeError(files.privateKey + " exists already; remove it first to make a new key");
  fs::create_directories(fs::path(files.privateKey).parent_path(), ec);
  if (ec) return makeError("cannot create " + fs::path(files.privateKey).parent_path().string() + ": " + ec.message());
  fs::permissions(fs::path(files.privateKey).parent_path(), fs::perms::owner_all, fs::perm_options::replace, ec);
  fs::create_directories(fs::path(files.publicKey).parent_path(), ec);
  if (ec) return makeError("cannot create " + fs::path(files.publicKey).parent_path().string() + ": " + ec.message());

  EVP_PKEY* raw = nullptr;
  std::unique_ptr<EVP_PKEY_CTX, decltype(&EVP_PKEY_CTX_free)> ctx(EVP_PKEY_CTX_new_id(EVP_PKEY_ED25519, nullptr),
                                                                  EVP_PKEY_CTX_free);
  if (!ctx || EVP_PKEY_keygen_init(ctx.get()) != 1 || EVP_PKEY_keygen(ctx.get(), &raw) != 1)
    return makeError("OpenSSL could not generate an Ed25519 key");
  Pkey key(raw);
  std::unique_ptr<BIO, BioFree> mem(BIO_new(BIO_s_mem()));
  if (!mem || PEM_write_bio_PrivateKey(mem.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1)
    return makeError("OpenSSL could not write the private key");
  char* pem = nullptr;
  const long pemSize = BIO_get_mem_data(mem.get(), &pem);
  // Created with mode 0600 from the start: the key is never readable by others, not even briefly.
  const int fd = ::open(files.privateKey.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) return makeError("cannot create " + files.privateKey);
  const bool written = pemSize > 0 && ::write(fd, pem, static_cast<std::size_t>(pemSize)) == pemSize;
  ::close(fd);
  if (!written) return makeError("cannot write " + files.privateKey);
  const std::string pub = publicKeyHex(key.get());
  if (auto st = writeFile(files.publicKey, pub + "\n"); !st) return Error{st.error()};
  return pub;
}

Result<Signature> signMessage(const std::string& privateKeyPath, const std::string& message) {
  struct stat info {};
  if (::stat(privateKeyPath.c_str(), &info) != 0)
    return makeError("no operator key at " + privateKeyPath + " (run 'groundwork operator init --name NAME')");
  if (info.st_mode & (S_IRWXG | S_IRWXO))
    return makeError(privateKeyPath + " can be read by other users; refusing to sign with it (chmod 600)");
  auto text = readFile(privateKeyPath, 64 * 1024);
  if (!text) return Error{text.error()};
  std::unique_ptr<BIO, BioFree> mem(BIO_new_mem_buf(text->data(), static_cast<int>(text->size())));
  Pkey key(mem ? PEM_read_bio_PrivateKey(mem.get(), nullptr, nullptr, nullptr) : nullptr);
  if (!key || EVP_PKEY_id(key.get()) != EVP_PKEY_ED25519)
    return makeError(privateKeyPath + " is not an Ed25519 private key");
  std::unique_ptr<EVP_MD_CTX, MdCtxFree> md(EVP_MD_CTX_new());
  unsigned char sig[64];
  std::size_t n = sizeof sig;
  if (!md || EVP_DigestSignInit(md.get(), nullptr, nullptr, nullptr, key.get()) != 1 ||
      EVP_DigestSign(md.get(), sig, &n, reinterpret_cast<const unsigned char*>(message.data()), message.size()) != 1)
    return makeError("OpenSSL could not sign with " + privateKeyPath);
  return Signature{publicKeyHex(key.get()), toHex(sig, n)};
}

bool verifySignature(const Signature& signature, const std::string& message) {
  std::string pub, sig;
  if (!fromHex(signature.publicKeyHex, pub) || pub.size() != 32) return false;
  if (!fromHex(signature.valueHex, sig) || sig.size() != 64) return false;
  Pkey key(EVP_PKEY_new_raw_public_key(EVP_PKEY_ED25519, nullptr,
                                       reinterpret_cast<const unsigned char*>(pub.data()), pub.size()));
  if (!key) return false;
  std::unique_ptr<EVP_MD_CTX, MdCtxFree> md(EVP_MD_CTX_new());
  return md && EVP_DigestVerifyInit(md.get(), nullptr, nullptr, nullptr, key.get()) == 1 &&
         EVP_DigestVerify(md.get(), reinterpret_cast<const unsigned char*>(sig.data()), sig.size(),
                          reinterpret_cast<const unsigned char*>(message.data()), message.size()) == 1;
}

std::vector<TrustedKey> trustedKeys(const std::string& dir) {
  std::vector<TrustedKey> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() != ".pub" || !it->is_regular_file(ec)) continue;
    auto text = readFile(it->path().string(), 4096);
    if (!text) continue;
    const std::string hex = trim(*text);
    std::string raw;
    if (!fromHex(hex, raw) || raw.size() != 32) continue;
    out.push_back({it->path().stem().string(), hex});
  }
  return out;
}

}  // namespace gw::robot
