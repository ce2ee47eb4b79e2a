#include "core/encoding.h"

#include <openssl/evp.h>

#include <climits>
#include <memory>

namespace gw {

std::string base64Encode(std::string_view bytes) {
  std::string out;
  // EVP_EncodeBlock takes an int length: encode in whole 3-byte groups of at most ~768 MB.
  constexpr std::size_t kChunk = std::size_t(INT_MAX / 4) / 3 * 3;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const std::size_t n = std::min(kChunk, bytes.size() - at);
    const std::size_t before = out.size();
    out.resize(before + (n + 2) / 3 * 4 + 1);  // + its terminating NUL
    const int written = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data() + before),
                                        reinterpret_cast<const unsigned char*>(bytes.data() + at), int(n));
    out.resize(before + std::size_t(written));
  }
  return out;
}

std::optional<std::string> base64Decode(std::string_view text) {
  std::unique_ptr<EVP_ENCODE_CTX, void (*)(EVP_ENCODE_CTX*)> ctx(EVP_ENCODE_CTX_new(), EVP_ENCODE_CTX_free);
  if (!ctx) return std::nullopt;
  EVP_DecodeInit(ctx.get());
  std::string out;
  out.resize(text.size() / 4 * 3 + 3 + 80);
  std::size_t written = 0;
  constexpr std::size_t kChunk = 1u << 20;
  bool ended = false;  // padding seen: only whitespace may follow
  for (std::size_t at = 0; at < text.size(); at += kChunk) {
    const std::size_t n = std::min(kChunk, text.size() - at);
    if (ended) {
      for (std::size_t i = at; i < at + n; ++i)
        if (text[i] != ' ' && text[i] != '\n' && text[i] != '\r' && text[i] != '\t') return std::nullopt;
      continue;
    }
    int got = 0;
    const int rc = EVP_DecodeUpdate(ctx.get(), reinterpret_cast<unsigned char*>(out.data() + written), &got,
                                    reinterpret_cast<const unsigned char*>(text.data() + at), int(n));
    if (rc < 0) return std::nullopt;
    written += std::size_t(got);
    ended = rc == 0;
  }
  int last = 0;
  if (EVP_DecodeFinal(ctx.get(), reinterpret_cast<unsigned char*>(out.data() + written), &last) < 0)
    return std::nullopt;
  written += std::size_t(last);
  out.resize(written);
  return out;
}

bool isValidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    int extra = 0;
    unsigned cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    }
    if ((c & 0xE0) == 0xC0) extra = 1, cp = c & 0x1F;
    else if ((c & 0xF0) == 0xE0) extra = 2, cp = c & 0x0F;
    else if ((c & 0xF8) == 0xF0) extra = 3, cp = c & 0x07;
    else return false;
    if (i + extra >= text.size()) return false;
    for (int k = 1; k <= extra; ++k) {
      const unsigned char cc = static_cast<unsigned char>(text[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3F);
    }
    const unsigned minimum[] = {0, 0x80, 0x800, 0x10000};
    if (cp < minimum[extra] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += std::size_t(extra) + 1;
  }
  return true;
}

std::string truncateUtf8(std::string_view text, std::size_t maxBytes) {
  if (text.size() <= maxBytes) return std::string(text);
  auto continuation = [&](std::size_t i) { return (static_cast<unsigned char>(text[i]) & 0xC0) == 0x80; };
  // text[cut] is the first byte left out: when it continues a character, that character started
  // before the cut and goes too (a character is at most 4 bytes, so 3 steps back at most).
  std::size_t cut = maxBytes;
  for (int back = 0; back < 3 && cut > 0 && continuation(cut); ++back) --cut;
  if (continuation(cut)) cut = maxBytes;  // stray continuation bytes: not a character to keep whole
  return std::string(text.substr(0, cut));
}

}  // namespace gw
