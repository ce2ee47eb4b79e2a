// MCAP (the ROS 2 default recording format), read as its specification lays it out: the magic,
// then records of opcode (1 byte), length (8 bytes, little-endian) and content; Schema, Channel
// and Message records at the top level or inside Chunks (compressed with zstd or lz4, their
// records' CRC-32 checked), and a Data End record before the summary. One pass over the data
// section on open indexes every message (where it lies, not its bytes); a message is read when
// a frame needs it, the last chunk decompressed kept for the next.
#include "recordings/recording.h"
#include "core/encoding.h"

#include "core/files.h"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstring>
#include <fstream>
#include <map>

namespace gw::recordings {
namespace {

constexpr char kMagic[8] = {char(0x89), 'M', 'C', 'A', 'P', '0', '\r', '\n'};
// A chunk that decompresses to more than this is corrupt (or more than one frame needs).
constexpr std::uint64_t kMaxChunkBytes = 1ull << 30;

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kDataEnd = 0x0F,
};

const char* opcodeName(std::uint8_t op) {
  static const char* names[] = {"",           "Header",        "Footer",           "Schema",
                                "Channel",    "Message",       "Chunk",            "Message Index",
                                "Chunk Index", "Attachment",   "Attachment Index", "Statistics",
                                "Metadata",   "Metadata Index", "Summary Offset",  "Data End"};
  return op < 16 ? names[op] : "unknown";
}

// Little-endian fields of one record's content; any read past the end marks it short.
class Fields {
 public:
  Fields(const char* data, std::uint64_t size) : p_(data), n_(size) {}
  template <class T>
  T number() {
    T v{};
    if (!take(sizeof(T))) return v;
    std::memcpy(&v, p_ + pos_ - sizeof(T), sizeof(T));  // MCAP is little-endian, as this host
    return v;
  }
  std::string string() {
    const auto n = number<std::uint32_t>();
    return take(n) ? std::string(p_ + pos_ - n, n) : std::string();
  }
  void skipMap() {
    const auto n = number<std::uint32_t>();
    take(n);
  }
  std::uint64_t pos() const { return pos_; }
  std::uint64_t left() const { return n_ - pos_; }
  bool ok() const { return ok_; }
  bool take(std::uint64_t k) {
    if (!ok_ || n_ - pos_ < k) return ok_ = false;
    pos_ += k;
    return true;
  }

 private:
  const char* p_;
  std::uint64_t n_, pos_ = 0;
  bool ok_ = true;
};

struct Channel {
  std::uint16_t schemaId = 0;
  std::string topic, encoding;
};

// Where a message's bytes lie: in the file (chunk < 0) or in a chunk's records.
struct MessageAt {
  std::int64_t chunk = -1;  // file offset of the Chunk record
  std::uint64_t offset = 0, size = 0;
};

class McapRecording : public Recording {
 public:
  explicit McapRecording(std::string path) : path_(std::move(path)) {}

  Status open() {
    file_.open(path_, std::ios::binary);
    if (!file_) return makeError(path_ + ": cannot open");
    file_.seekg(0, std::ios::end);
    size_ = std::uint64_t(file_.tellg());
    char magic[8];
    if (!readAt(0, magic, 8) || std::memcmp(magic, kMagic, 8) != 0)
      return makeError(path_ + ": not an MCAP file (no MCAP magic at its start)");
    std::uint64_t at = 8;
    int record = 0;
    for (;; ++record) {
      if (at == size_)
        return makeError(path_ + ": truncated: the data section ends after record " +
                         std::to_string(record) + " (byte " + std::to_string(at) +
                         ") without a Data End record or a footer");
      char head[9];
      if (size_ - at < 9 || !readAt(at, head, 9))
        return makeError(path_ + ": record " + std::to_string(record + 1) + " at byte " +
                         std::to_string(at) + " is truncated: cut short in its opcode and length");
      const auto op = std::uint8_t(head[0]);
      std::uint64_t length;
      std::memcpy(&length, head + 1, 8);
      const std::string name = recordText(record + 1, op, at);
      if (length > size_ - at - 9)
        return makeError(name + " is truncated: it declares " + std::to_string(length) +
                         " bytes, but only " + std::to_string(size_ - at - 9) + " remain");
      if (op == kDataEnd || op == kFooter) break;
      if (op == kChunk) {
        if (auto st = indexChunk(at, length, name); !st) return st;
      } else if (op == kSchema || op == kChannel || op == kMessage) {
        std::string content(length, '\0');
        if (!readAt(at + 9, content.data(), length)) return makeError(name + ": cannot be read");
        if (auto st = take(op, content.data(), length, {-1, at + 9}, name); !st) return st;
      }
      at += 9 + length;
    }
    char tail[8];
    if (!readAt(size_ - 8, tail, 8) || std::memcmp(tail, kMagic, 8) != 0)
      return makeError(path_ + ": truncated: the file does not end with the MCAP magic (its " +
                       "summary or footer is cut short)");
    buildTopics();
    if (topics_.empty()) return makeError(path_ + ": the recording holds no messages");
    return {};
  }

  const std::string& path() const override { return path_; }
  std::string formatName() const override { return "MCAP"; }
  const std::vector<RecordedTopic>& topics() const override { return topics_; }

  Result<std::string> message(std::size_t topic, std::size_t index) override {
    if (topic >= messages_.size() || index >= messages_[topic].size())
      return makeError(path_ + ": no such message");
    const MessageAt& m = messages_[topic][index];
    if (m.chunk < 0) {
      std::string bytes(m.size, '\0');
      if (!readAt(m.offset, bytes.data(), m.size))
        return makeError(recordName(topic, index) + ": cannot be read");
      return bytes;
    }
    if (cachedChunk_ != m.chunk) {
      auto records = chunkRecords(std::uint64_t(m.chunk),
                                  path_ + ": the chunk at byte " + std::to_string(m.chunk));
      if (!records) return Error{records.error()};
      cache_ = std::move(*records);
      cachedChunk_ = m.chunk;
    }
    if (m.offset + m.size > cache_.size())
      return makeError(recordName(topic, index) + ": lies outside its chunk");
    return cache_.substr(m.offset, m.size);
  }

 private:
  std::string recordText(int record, std::uint8_t op, std::uint64_t at) const {
    return path_ + ": record " + std::to_string(record) + " (" + opcodeName(op) + " at byte " +
           std::to_string(at) + ")";
  }

  bool readAt(std::uint64_t at, char* out, std::uint64_t n) {
    file_.clear();
    file_.seekg(std::streamoff(at));
    file_.read(out, std::streamsize(n));
    return std::uint64_t(file_.gcount()) == n;
  }

  // A Schema, Channel or Message record's content; `where` says where its content starts.
  Status take(std::uint8_t op, const char* content, std::uint64_t length, MessageAt where,
              const std::string& name) {
    Fields f(content, length);
    if (op == kSchema) {
      const auto id = f.number<std::uint16_t>();
      schemas_[id] = f.string();  // the name; encoding and data are not needed
    } else if (op == kChannel) {
      const auto id = f.number<std::uint16_t>();
      Channel c;
      c.schemaId = f.number<std::uint16_t>();
      c.topic = f.string();
      c.encoding = f.string();
      f.skipMap();
      if (f.ok()) channels_[id] = std::move(c);
    } else {
      const auto channel = f.number<std::uint16_t>();
      f.number<std::uint32_t>();  // sequence
      const auto logTime = f.number<std::uint64_t>();
      f.number<std::uint64_t>();  // publish time
      if (f.ok()) {
        where.offset += f.pos();
        where.size = f.left();
        pending_.push_back({channel, std::int64_t(logTime), where});
      }
    }
    if (!f.ok()) return makeError(name + ": the record's fields run past its length (corrupt)");
    return {};
  }

  // The decompressed records of the Chunk record at `at`, their CRC checked.
  Result<std::string> chunkRecords(std::uint64_t at, const std::string& name) {
    char head[9];
    if (!readAt(at, head, 9)) return makeError(name + ": cannot be read");
    std::uint64_t length;
    std::memcpy(&length, head + 1, 8);
    std::string content(length, '\0');
    if (!readAt(at + 9, content.data(), length)) return makeError(name + ": cannot be read");
    Fields f(content.data(), length);
    f.number<std::uint64_t>();  // message start time
    f.number<std::uint64_t>();  // message end time
    const auto uncompressedSize = f.number<std::uint64_t>();
    const auto crc = f.number<std::uint32_t>();
    const std::string compression = f.string();
    const auto recordsLength = f.number<std::uint64_t>();
    if (!f.ok() || recordsLength != f.left())
      return makeError(name + ": the chunk's fields do not add up to its length (corrupt)");
    if (uncompressedSize > kMaxChunkBytes)
      return makeError(name + ": the chunk declares " + std::to_string(uncompressedSize) +
                       " bytes uncompressed, more than this reader accepts");
    const char* data = content.data() + f.pos();
    std::string records;
    if (compression.empty()) {
      records.assign(data, recordsLength);
    } else if (compression == "zstd") {
      auto zstd = decompressZstd(data, recordsLength, uncompressedSize);
      if (!zstd) return makeError(name + ": " + zstd.error());
      records = std::move(*zstd);
    } else if (compression == "lz4") {
      auto lz4 = decompressLz4(data, recordsLength, uncompressedSize);
      if (!lz4) return makeError(name + ": " + lz4.error());
      records = std::move(*lz4);
    } else {
      return makeError(name + ": unknown chunk compression '" + truncateUtf8(compression, 40) +
                       "' (accepted: none, zstd, lz4)");
    }
    if (records.size() != uncompressedSize)
      return makeError(name + ": the chunk holds " + std::to_string(records.size()) +
                       " bytes, not the " + std::to_string(uncompressedSize) + " declared");
    const auto actual =
        std::uint32_t(crc32(0L, reinterpret_cast<const Bytef*>(records.data()), uInt(records.size())));
    if (crc != 0 && actual != crc)
      return makeError(name + ": CRC mismatch: the chunk's records have CRC-32 " + hex(actual) +
                       " but the chunk records " + hex(crc) + " (corrupt)");
    return records;
  }

  // The output buffer of a decompression: it starts near the compressed size and grows (up to
  // what the chunk declares) only as bytes come out, so a chunk of a few bytes that declares a
  // gigabyte allocates a gigabyte only if its data really unpacks to it.
  // One byte more than declared at most: room for the decoder to finish, and to show a chunk that
  // unpacks to more than it declares.
  static std::size_t firstCapacity(std::uint64_t compressed, std::uint64_t expected) {
    return std::size_t(std::min<std::uint64_t>(expected + 1, std::max<std::uint64_t>(1 << 16, 8 * compressed)));
  }
  static bool grow(std::string& out, std::uint64_t expected) {
    if (out.size() >= expected + 1) return false;
    out.resize(std::size_t(std::min<std::uint64_t>(expected + 1, 2 * std::uint64_t(out.size()))));
    return true;
  }

  static Result<std::string> decompressZstd(const char* data, std::uint64_t size, std::uint64_t expected) {
    ZSTD_DStream* stream = ZSTD_createDStream();
    if (!stream) return makeError("cannot start zstd decompression");
    std::string out(firstCapacity(size, expected), '\0');
    ZSTD_inBuffer in{data, std::size_t(size), 0};
    ZSTD_outBuffer target{out.data(), out.size(), 0};
    std::size_t result = 1;
    while (true) {
      result = ZSTD_decompressStream(stream, &target, &in);
      if (ZSTD_isError(result) || (result == 0 && in.pos == in.size)) break;  // an error, or every frame read
      if (target.pos == target.size) {  // more may come: grow, up to the declared size
        if (!grow(out, expected)) break;
        target.dst = out.data(), target.size = out.size();
      } else if (in.pos == in.size) {
        break;  // the data ends inside a frame
      }
    }
    ZSTD_freeDStream(stream);
    if (ZSTD_isError(result))
      return makeError(std::string("the zstd data is corrupt (") + ZSTD_getErrorName(result) + ")");
    if (result != 0 || target.pos != expected || in.pos != in.size)
      return makeError("the zstd data does not decompress to the " + std::to_string(expected) + " bytes declared");
    out.resize(target.pos);
    return out;
  }

  static Result<std::string> decompressLz4(const char* data, std::uint64_t size,
                                           std::uint64_t expected) {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
      return makeError("cannot start lz4 decompression");
    std::string out(firstCapacity(size, expected), '\0');
    std::size_t inPos = 0, outPos = 0;
    std::size_t result = 1;
    while (result != 0 && inPos < size && outPos <= expected) {
      if (outPos == out.size() && !grow(out, expected)) break;
      std::size_t outSize = out.size() - outPos, inSize = std::size_t(size - inPos);
      result = LZ4F_decompress(ctx, out.data() + outPos, &outSize, data + inPos, &inSize, nullptr);
      if (LZ4F_isError(result)) break;
      inPos += inSize, outPos += outSize;
      if (inSize == 0 && outSize == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(result))
      return makeError(std::string("the lz4 data is corrupt (") + LZ4F_getErrorName(result) + ")");
    if (outPos != expected || result != 0)
      return makeError("the lz4 data decompresses to " + std::string(result != 0 ? "more than " : "") +
                       std::to_string(outPos) + " bytes, not the " + std::to_string(expected) + " declared");
    out.resize(outPos);
    return out;
  }

  static std::string hex(std::uint32_t v) {
    char text[11];
    std::snprintf(text, sizeof text, "0x%08x", v);
    return text;
  }

  Status indexChunk(std::uint64_t at, std::uint64_t, const std::string& name) {
    auto records = chunkRecords(at, name);
    if (!records) return Error{records.error()};
    std::uint64_t pos = 0;
    for (int inner = 1; pos < records->size(); ++inner) {
      const std::string innerName = name + ", its record " + std::to_string(inner);
      if (records->size() - pos < 9) return makeError(innerName + " is cut short (corrupt)");
      const auto op = std::uint8_t((*records)[pos]);
      std::uint64_t length;
      std::memcpy(&length, records->data() + pos + 1, 8);
      if (length > records->size() - pos - 9)
        return makeError(innerName + " runs past the end of the chunk (corrupt)");
      if (op == kSchema || op == kChannel || op == kMessage)
        if (auto st = take(op, records->data() + pos + 9, length,
                           {std::int64_t(at), pos + 9}, innerName);
            !st)
          return st;
      pos += 9 + length;
    }
    return {};
  }

  void buildTopics() {
    std::map<std::uint16_t, std::size_t> byChannel;
    for (const auto& p : pending_) {
      auto c = channels_.find(p.channel);
      if (c == channels_.end()) continue;  // a message of a channel never declared
      auto [it, added] = byChannel.emplace(p.channel, topics_.size());
      if (added) {
        RecordedTopic t;
        t.info.topic = c->second.topic;
        auto s = schemas_.find(c->second.schemaId);
        t.info.type = s == schemas_.end() ? std::string() : s->second;
        t.kind = kindOfType(t.info.type);
        t.encoding = c->second.encoding;
        topics_.push_back(std::move(t));
        messages_.emplace_back();
      }
      topics_[it->second].timesNs.push_back(p.logTimeNs);
      topics_[it->second].info.messages++;
      messages_[it->second].push_back(p.where);
    }
    pending_.clear();
  }

  struct Pending {
    std::uint16_t channel;
    std::int64_t logTimeNs;
    MessageAt where;
  };

  std::string path_;
  std::ifstream file_;
  std::uint64_t size_ = 0;
  std::map<std::uint16_t, std::string> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::vector<Pending> pending_;
  std::vector<RecordedTopic> topics_;
  std::vector<std::vector<MessageAt>> messages_;
  std::int64_t cachedChunk_ = -1;
  std::string cache_;
};

}  // namespace

Result<std::unique_ptr<Recording>> openMcap(const std::string& path) {
  if (auto st = checkReadableFile(path, ~0ull); !st) return Error{st.error()};
  auto mcap = std::make_unique<McapRecording>(path);
  if (auto st = mcap->open(); !st) return Error{st.error()};
  return std::unique_ptr<Recording>(std::move(mcap));
}

}  // namespace gw::recordings
