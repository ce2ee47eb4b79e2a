// ROS 1 bags through Debian's rosbag_storage, loaded with the first bag (bag_module.h): the bag's
// index gives every connection and the time of every message; a message's bytes are read when a
// frame needs them. Every exception rosbag throws (a truncated or unindexed bag, a bad chunk)
// becomes an error naming the file.
#include "recordings/bag_module.h"
#include "recordings/recording.h"

#include "core/encoding.h"
#include "core/files.h"
#include "core/modules.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <vector>

namespace gw::recordings {
namespace {

// rosbag_storage trusts the lengths a bag declares: a message record whose data length says
// 0xF0000000 makes it allocate 4 GB and copy past its chunk buffer (issue 23, row 7), and an index
// offset outside a chunk reads outside it. So the bag's record structure is walked here first,
// after the ROS bag 2.0 format: every record's header and data must lie in the file, every record
// inside an uncompressed chunk in that chunk, every index entry must point at a record of its
// chunk that leads to a message, and a compressed chunk may declare no more than kMaxBagChunkBytes.
constexpr std::uint64_t kMaxBagChunkBytes = 1ull << 30;
constexpr std::uint32_t kMaxRecordHeader = 1u << 20;

struct BagRecord {
  std::uint64_t at = 0;  // where the record starts
  std::map<std::string, std::string> fields;
  std::uint64_t dataAt = 0;
  std::uint32_t dataLength = 0;
  std::uint64_t end() const { return dataAt + dataLength; }
  int op() const {
    auto it = fields.find("op");
    return it == fields.end() || it->second.size() != 1 ? -1 : int(std::uint8_t(it->second[0]));
  }
  template <class T>
  std::optional<T> number(const char* name) const {
    auto it = fields.find(name);
    if (it == fields.end() || it->second.size() != sizeof(T)) return std::nullopt;
    T v;
    std::memcpy(&v, it->second.data(), sizeof v);  // little-endian, as this host
    return v;
  }
};

struct BagChunk {
  std::uint64_t at = 0, size = 0;
  bool compressed = false;
  std::set<std::uint64_t> leadsToMessage;  // offsets of the records that lead to a message
};

class BagStructure {
 public:
  BagStructure(const std::string& path, std::uint64_t fileBytes) : path_(path), size_(fileBytes), in_(path, std::ios::binary) {}

  Status check() {
    if (!in_) return makeError(path_ + ": cannot open for reading");
    char version[13];
    if (!readAt(0, version, 13) || std::memcmp(version, "#ROSBAG V2.0\n", 13) != 0)
      return makeError(path_ + ": not a ROS 1 bag of format 2.0 (no '#ROSBAG V2.0' line at its start)");
    std::uint64_t indexPos = 0;
    std::vector<std::uint64_t> chunkPositions;
    std::map<std::uint64_t, BagChunk> chunks;
    const BagChunk* last = nullptr;  // the chunk the index data records that follow it belong to
    std::set<std::uint64_t> recordStarts;
    for (std::uint64_t at = 13; at < size_;) {
      auto record = readRecord(at, size_, "the record at byte " + std::to_string(at));
      if (!record) return Error{record.error()};
      recordStarts.insert(at);
      const std::string name = path_ + ": the record at byte " + std::to_string(at);
      switch (record->op()) {
        case 0x03:  // bag header
          indexPos = record->number<std::uint64_t>("index_pos").value_or(0);
          break;
        case 0x05: {  // chunk
          auto chunk = checkChunk(*record, name);
          if (!chunk) return Error{chunk.error()};
          last = &(chunks[at] = std::move(chunk).value());
          break;
        }
        case 0x04:  // index data: (time, offset) entries into the chunk before it
          if (auto st = checkIndex(*record, last, name); !st) return st;
          break;
        case 0x06:  // chunk info
          chunkPositions.push_back(record->number<std::uint64_t>("chunk_pos").value_or(~0ull));
          break;
        case 0x02: case 0x07: case 0x01:
          break;
        default:
          return makeError(name + " has an unknown op (corrupt)");
      }
      at = record->end();
    }
    if (indexPos != 0 && indexPos != size_ && !recordStarts.count(indexPos))
      return makeError(path_ + ": the bag header's index position " + std::to_string(indexPos) +
                       " is not the start of a record (corrupt)");
    for (std::uint64_t pos : chunkPositions)
      if (!chunks.count(pos))
        return makeError(path_ + ": a chunk info names a chunk at byte " + std::to_string(pos) +
                         ", where there is none (corrupt)");
    maxChunk_ = 0;
    for (const auto& [at, c] : chunks) maxChunk_ = std::max(maxChunk_, c.size);
    return {};
  }

  // No message of this bag can be longer than its longest chunk.
  std::uint64_t maxMessageBytes() const { return maxChunk_; }

 private:
  bool readAt(std::uint64_t at, char* out, std::uint64_t n) {
    in_.clear();
    in_.seekg(std::streamoff(at));
    in_.read(out, std::streamsize(n));
    return std::uint64_t(in_.gcount()) == n;
  }

  // `bytes` as a ROS header: fields of a 4-byte length and "name=value" that fill it exactly.
  static Result<std::map<std::string, std::string>> headerFields(const std::string& bytes, const std::string& name) {
    std::map<std::string, std::string> fields;
    for (std::size_t pos = 0; pos < bytes.size();) {
      std::uint32_t fieldLength = 0;
      if (bytes.size() - pos < 4) return makeError(name + " has a header field cut short (corrupt)");
      std::memcpy(&fieldLength, bytes.data() + pos, 4);
      pos += 4;
      if (fieldLength > bytes.size() - pos) return makeError(name + " has a header field longer than its header (corrupt)");
      const std::string field = bytes.substr(pos, fieldLength);
      pos += fieldLength;
      const auto eq = field.find('=');
      if (eq == std::string::npos) return makeError(name + " has a header field without '=' (corrupt)");
      fields[field.substr(0, eq)] = field.substr(eq + 1);
    }
    return fields;
  }

  // A connection record's data is a ROS header too (topic, type, md5sum, message_definition),
  // which rosbag parses without checking its field lengths.
  Status checkConnectionData(const BagRecord& r, const std::string& name) {
    if (r.dataLength > kMaxRecordHeader)
      return makeError(name + ": a connection header of " + std::to_string(r.dataLength) + " bytes (corrupt)");
    std::string data(r.dataLength, '\0');
    if (!readAt(r.dataAt, data.data(), data.size())) return makeError(name + " cannot be read");
    auto fields = headerFields(data, name + "'s connection header");
    if (!fields) return Error{fields.error()};
    return {};
  }

  // The record at `at`, which must end by `limit`: its header length, header fields and data
  // length read and checked, its data not read (a connection record's data is checked too).
  Result<BagRecord> readRecord(std::uint64_t at, std::uint64_t limit, const std::string& what) {
    const std::string name = path_ + ": " + what;
    BagRecord r;
    r.at = at;
    std::uint32_t headerLength = 0;
    if (limit - at < 4 || !readAt(at, reinterpret_cast<char*>(&headerLength), 4))
      return makeError(name + " is cut short (truncated or corrupt)");
    if (headerLength > kMaxRecordHeader || headerLength > limit - at - 4)
      return makeError(name + " declares a header of " + std::to_string(headerLength) + " bytes, more than " +
                       (headerLength > kMaxRecordHeader ? "a record header needs" : "what is left of it holds") +
                       " (truncated or corrupt)");
    std::string header(headerLength, '\0');
    if (!readAt(at + 4, header.data(), headerLength)) return makeError(name + " cannot be read");
    auto fields = headerFields(header, name);
    if (!fields) return Error{fields.error()};
    r.fields = std::move(fields).value();
    const std::uint64_t lengthAt = at + 4 + headerLength;
    if (limit - lengthAt < 4 || !readAt(lengthAt, reinterpret_cast<char*>(&r.dataLength), 4))
      return makeError(name + " is cut short before its data length (truncated or corrupt)");
    r.dataAt = lengthAt + 4;
    if (r.dataLength > limit - r.dataAt)
      return makeError(name + " declares " + std::to_string(r.dataLength) + " bytes of data, but only " +
                       std::to_string(limit - r.dataAt) + " are left where it lies (truncated or corrupt)");
    if (r.op() == 0x07)
      if (auto st = checkConnectionData(r, name); !st) return Error{st.error()};
    return r;
  }

  Result<BagChunk> checkChunk(const BagRecord& record, const std::string& name) {
    BagChunk c;
    c.at = record.at;
    const auto compression = record.fields.find("compression");
    const auto size = record.number<std::uint32_t>("size");
    if (compression == record.fields.end() || !size) return makeError(name + ": a chunk without compression or size (corrupt)");
    c.size = *size;
    if (compression->second != "none") {
      if (compression->second != "bz2" && compression->second != "lz4")
        return makeError(name + ": unknown chunk compression '" + truncateUtf8(compression->second, 40) + "'");
      if (c.size > kMaxBagChunkBytes)
        return makeError(name + ": the chunk declares " + std::to_string(c.size) +
                         " bytes uncompressed, more than this reader accepts");
      c.compressed = true;
      return c;
    }
    if (c.size != record.dataLength)
      return makeError(name + ": an uncompressed chunk of " + std::to_string(record.dataLength) +
                       " bytes declares " + std::to_string(c.size) + " (corrupt)");
    // Each record in the chunk; offsets are counted from the chunk's data.
    std::vector<std::pair<std::uint64_t, int>> inner;  // offset, op
    for (std::uint64_t at = record.dataAt; at < record.end();) {
      auto r = readRecord(at, record.end(), "the record at byte " + std::to_string(at) + " (in the chunk at byte " +
                                                std::to_string(record.at) + ")");
      if (!r) return Error{r.error()};
      inner.emplace_back(at - record.dataAt, r->op());
      at = r->end();
    }
    // rosbag reads from an index offset over connection and message definition records up to the
    // message: an offset leads to a message when one follows before anything else.
    bool message = false;
    for (auto it = inner.rbegin(); it != inner.rend(); ++it) {
      message = it->second == 0x02 || (message && (it->second == 0x07 || it->second == 0x01));
      if (message) c.leadsToMessage.insert(it->first);
    }
    return c;
  }

  Status checkIndex(const BagRecord& record, const BagChunk* chunk, const std::string& name) {
    const auto count = record.number<std::uint32_t>("count");
    if (!count || std::uint64_t(*count) * 12 != record.dataLength)
      return makeError(name + ": an index whose count does not match its length (corrupt)");
    if (!chunk) return makeError(name + ": an index before any chunk (corrupt)");
    std::string data(record.dataLength, '\0');
    if (!readAt(record.dataAt, data.data(), data.size())) return makeError(name + " cannot be read");
    for (std::uint32_t i = 0; i < *count; ++i) {
      std::uint32_t offset;
      std::memcpy(&offset, data.data() + 12 * i + 8, 4);
      const bool fine = chunk->compressed ? offset < chunk->size : chunk->leadsToMessage.count(offset) > 0;
      if (!fine)
        return makeError(name + ": index entry " + std::to_string(i) + " points at byte " + std::to_string(offset) +
                         " of the chunk at byte " + std::to_string(chunk->at) + ", where no message starts (corrupt)");
    }
    return {};
  }

  std::string path_;
  std::uint64_t size_;
  std::ifstream in_;
  std::uint64_t maxChunk_ = 0;
};


// The bag as rosbag reads it, through the module (bag_module.h).
const BagModule* bagModule(std::string& error) {
  static std::string loadError;
  static const BagModule* module = static_cast<const BagModule*>(
      modules::load("libgw_rosbag.so", GW_ROSBAG_MODULE, "gw_rosbag_module", kBagModuleVersion, loadError));
  error = loadError;
  return module;
}

class BagRecording : public Recording {
 public:
  BagRecording(const BagModule* module, std::string path, std::uint64_t maxMessageBytes)
      : module_(module), path_(std::move(path)), maxMessageBytes_(maxMessageBytes) {}
  ~BagRecording() override {
    if (bag_) module_->close(bag_);
  }
  BagRecording(const BagRecording&) = delete;
  BagRecording& operator=(const BagRecording&) = delete;

  Status open() {
    BagIndex index;
    std::string error;
    bag_ = module_->open(path_, index, error);
    if (!bag_)
      return makeError(path_ + ": not a readable ROS 1 bag (" + error + "; a bag cut short has no index)");
    for (auto& topic : index.topics) {
      RecordedTopic t;
      t.info.topic = std::move(topic.name);
      t.info.type = std::move(topic.type);
      t.kind = kindOfType(t.info.type);
      t.encoding = "ros1";
      t.timesNs = std::move(topic.timesNs);
      t.info.messages = int(t.timesNs.size());
      topics_.push_back(std::move(t));
    }
    if (topics_.empty()) return makeError(path_ + ": the bag holds no messages");
    return {};
  }

  const std::string& path() const override { return path_; }
  std::string formatName() const override { return "ROS 1 bag"; }
  const std::vector<RecordedTopic>& topics() const override { return topics_; }

  Result<std::string> message(std::size_t topic, std::size_t index) override {
    if (topic >= topics_.size() || index >= topics_[topic].timesNs.size()) return makeError(path_ + ": no such message");
    std::string bytes, error;
    if (!module_->message(bag_, topic, index, maxMessageBytes_, bytes, error))
      return makeError(recordName(topic, index) + ": " + error);
    return bytes;
  }

 private:
  const BagModule* module_;
  std::string path_;
  std::uint64_t maxMessageBytes_;
  void* bag_ = nullptr;
  std::vector<RecordedTopic> topics_;
};

}  // namespace

Result<std::unique_ptr<Recording>> openBag(const std::string& path) {
  if (auto st = checkReadableFile(path, ~0ull); !st) return Error{st.error()};
  BagStructure structure(path, std::filesystem::file_size(path));
  if (auto st = structure.check(); !st) {  // "<path>: not a readable ROS 1 bag (<what is wrong>)"
    const std::string& e = st.error();
    const std::string why = e.rfind(path + ": ", 0) == 0 ? e.substr(path.size() + 2) : e;
    return makeError(path + ": not a readable ROS 1 bag (" + why + ")");
  }
  std::string error;
  const BagModule* module = bagModule(error);
  if (!module) return makeError(path + ": cannot read ROS 1 bags: " + error);
  auto bag = std::make_unique<BagRecording>(module, path, structure.maxMessageBytes());
  if (auto st = bag->open(); !st) return Error{st.error()};
  return std::unique_ptr<Recording>(std::move(bag));
}

}  // namespace gw::recordings
