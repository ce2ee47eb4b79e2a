// Issue 23: recordings whose declared sizes exceed what the file (or the message) can hold are
// refused before anything of that size is allocated: a bag message whose data length says
// 0xF0000000 (the sample bag, row 7), a bag index entry pointing outside its chunk, an MCAP chunk
// of a few bytes declaring a gigabyte uncompressed (zstd and lz4), a CameraInfo whose distortion
// list declares more coefficients than the message holds. Peak memory stays far below the sizes
// declared (getrusage of this process).
#include "recordings/message_codecs.h"
#include "recordings/recording.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <lz4frame.h>
#include <zstd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/resource.h>

namespace declared_sizes_test {

using namespace gw;
using namespace gw::recordings;

namespace {

std::string scratchFile(const std::string& name, const std::string& bytes) {
  const std::string dir = test::scratchRoot() + "/declared_sizes";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

long peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

std::uint32_t u32(const std::string& b, std::size_t at) {
  std::uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
void putU32(std::string& b, std::size_t at, std::uint32_t v) { std::memcpy(b.data() + at, &v, 4); }

// ROS bag 2.0 records of the sample bag: where each starts, its op, where its data length lies.
struct BagRecord {
  std::size_t at, lengthAt;
  int op;
  std::size_t dataAt() const { return lengthAt + 4; }
};
BagRecord recordAt(const std::string& b, std::size_t at) {
  BagRecord r{at, at + 4 + u32(b, at), -1};
  for (std::size_t p = at + 4; p < r.lengthAt; p += 4 + u32(b, p))
    if (b.compare(p + 4, 3, "op=") == 0) r.op = std::uint8_t(b[p + 7]);
  return r;
}
std::size_t next(const std::string& b, const BagRecord& r) { return r.dataAt() + u32(b, r.lengthAt); }

const std::string kSampleBag = std::string(GW_SOURCE_DIR) + "/resources/samples/redwood_livingroom.bag";

// The sample bag's first chunk and the first message record in it.
std::pair<BagRecord, BagRecord> firstChunkAndMessage(const std::string& bag) {
  std::size_t at = 13;
  while (recordAt(bag, at).op != 0x05) at = next(bag, recordAt(bag, at));
  const BagRecord chunk = recordAt(bag, at);
  std::size_t inner = chunk.dataAt();
  while (recordAt(bag, inner).op != 0x02) inner = next(bag, recordAt(bag, inner));
  return {chunk, recordAt(bag, inner)};
}

// An MCAP file: magic, a Header, one Chunk of `compression` declaring `uncompressed` bytes, a
// Data End record and the closing magic.
std::string mcapWithChunk(const std::string& compression, std::uint64_t uncompressed, const std::string& data) {
  const std::string magic("\x89MCAP0\r\n", 8);
  auto record = [](std::uint8_t op, const std::string& content) {
    std::string r(1, char(op));
    const std::uint64_t n = content.size();
    r.append(reinterpret_cast<const char*>(&n), 8);
    return r + content;
  };
  auto u64 = [](std::uint64_t v) { return std::string(reinterpret_cast<const char*>(&v), 8); };
  auto str = [](const std::string& s) {
    const std::uint32_t n = std::uint32_t(s.size());
    return std::string(reinterpret_cast<const char*>(&n), 4) + s;
  };
  const std::string header = record(0x01, str("ros2") + str("test"));
  const std::string chunk = record(0x06, u64(0) + u64(0) + u64(uncompressed) + std::string(4, '\0') +
                                             str(compression) + u64(data.size()) + data);
  const std::string dataEnd = record(0x0F, std::string(4, '\0'));
  return magic + header + chunk + dataEnd + magic;
}

}  // namespace

class DeclaredSizesTest : public QObject {
  Q_OBJECT

 private slots:
  void the_sample_bag_opens() {
    auto bag = openBag(kSampleBag);
    QVERIFY2(bag, bag ? "" : bag.error().c_str());
    QVERIFY(!(*bag)->topics().empty());
    auto m = (*bag)->message(0, 0);
    QVERIFY2(m, m ? "" : m.error().c_str());
  }

  void a_bag_message_declaring_0xF0000000_bytes_is_refused_on_open() {
    std::string bag = readBytes(kSampleBag);
    const auto [chunk, message] = firstChunkAndMessage(bag);
    putU32(bag, message.lengthAt, 0xF0000000u);
    const std::string path = scratchFile("huge_message.bag", bag);
    auto opened = openBag(path);
    QVERIFY(!opened);
    qInfo("%s", opened.error().c_str());
    QVERIFY2(opened.error().find(path + ": not a readable ROS 1 bag (the record at byte " + std::to_string(message.at) +
                                 " (in the chunk at byte " + std::to_string(chunk.at) + ")") == 0,
             opened.error().c_str());
    QVERIFY2(opened.error().find("declares 4026531840 bytes of data") != std::string::npos, opened.error().c_str());
    QVERIFY(peakRssMb() < 1024);
  }

  void a_bag_index_entry_outside_its_chunk_is_refused() {
    std::string bag = readBytes(kSampleBag);
    const auto [chunk, message] = firstChunkAndMessage(bag);
    // The first index data record after the chunk: its first entry's offset (after 8 bytes of time).
    const BagRecord index = recordAt(bag, next(bag, chunk));
    QCOMPARE(index.op, 0x04);
    putU32(bag, index.dataAt() + 8, u32(bag, chunk.lengthAt) + 1000);
    const std::string path = scratchFile("index_outside.bag", bag);
    auto opened = openBag(path);
    QVERIFY(!opened);
    QVERIFY2(opened.error().find("where no message starts") != std::string::npos, opened.error().c_str());
  }

  void a_bag_cut_inside_a_record_is_refused() {
    const std::string bag = readBytes(kSampleBag);
    const auto [chunk, message] = firstChunkAndMessage(bag);
    const std::string path = scratchFile("cut.bag", bag.substr(0, message.dataAt() + 10));
    auto opened = openBag(path);
    QVERIFY(!opened);
    QVERIFY2(opened.error().find("truncated or corrupt") != std::string::npos, opened.error().c_str());
  }

  // A real zstd or lz4 frame of 100 bytes in a chunk that declares 1 GiB uncompressed: the reader
  // used to allocate (and zero) the gigabyte before it found out.
  void an_mcap_chunk_of_a_few_bytes_declaring_a_gigabyte_allocates_none_of_it() {
    const std::string plain(100, 'r');
    std::string zstd(ZSTD_compressBound(plain.size()), '\0');
    zstd.resize(ZSTD_compress(zstd.data(), zstd.size(), plain.data(), plain.size(), 3));
    std::string lz4(LZ4F_compressFrameBound(plain.size(), nullptr), '\0');
    lz4.resize(LZ4F_compressFrame(lz4.data(), lz4.size(), plain.data(), plain.size(), nullptr));
    for (const auto& [compression, data] : {std::pair<std::string, std::string>{"zstd", zstd}, {"lz4", lz4}}) {
      const std::string path = scratchFile("bomb_" + compression + ".mcap", mcapWithChunk(compression, 1ull << 30, data));
      auto opened = openMcap(path);
      QVERIFY(!opened);
      qInfo("%s", opened.error().c_str());
      QVERIFY2(opened.error().find("1073741824") != std::string::npos, opened.error().c_str());
      QVERIFY2(peakRssMb() < 512, std::to_string(peakRssMb()).c_str());
    }
    const std::string path = scratchFile("too_big.mcap", mcapWithChunk("zstd", (1ull << 30) + 1, "x"));
    auto opened = openMcap(path);
    QVERIFY(!opened);
    QVERIFY2(opened.error().find("more than this reader accepts") != std::string::npos, opened.error().c_str());
  }

  // The output buffer grows as the data unpacks: a chunk of 3 MB of records (a 3 MB message)
  // that compresses to a few kilobytes still reads back whole, in zstd (one frame and two) and lz4.
  void compressed_chunks_that_unpack_to_what_they_declare_read_back_whole() {
    auto rec = [](std::uint8_t op, const std::string& content) {
      std::string r(1, char(op));
      const std::uint64_t n = content.size();
      r.append(reinterpret_cast<const char*>(&n), 8);
      return r + content;
    };
    auto str = [](const std::string& s) {
      const std::uint32_t n = std::uint32_t(s.size());
      return std::string(reinterpret_cast<const char*>(&n), 4) + s;
    };
    auto pod = [](auto v) { return std::string(reinterpret_cast<const char*>(&v), sizeof v); };
    const std::string payload(3u << 20, 'r');
    const std::string records =
        rec(0x03, pod(std::uint16_t(1)) + str("sensor_msgs/msg/Image") + str("ros2msg") + str("")) +
        rec(0x04, pod(std::uint16_t(1)) + pod(std::uint16_t(1)) + str("/image") + str("cdr") + pod(std::uint32_t(0))) +
        rec(0x05, pod(std::uint16_t(1)) + pod(std::uint32_t(0)) + pod(std::uint64_t(1)) + pod(std::uint64_t(1)) + payload);
    auto zstdOf = [](const std::string& plain) {
      std::string out(ZSTD_compressBound(plain.size()), '\0');
      out.resize(ZSTD_compress(out.data(), out.size(), plain.data(), plain.size(), 3));
      return out;
    };
    std::string lz4(LZ4F_compressFrameBound(records.size(), nullptr), '\0');
    lz4.resize(LZ4F_compressFrame(lz4.data(), lz4.size(), records.data(), records.size(), nullptr));
    const std::size_t half = records.size() / 2;
    const std::pair<std::string, std::string> chunks[] = {
        {"zstd", zstdOf(records)}, {"zstd", zstdOf(records.substr(0, half)) + zstdOf(records.substr(half))}, {"lz4", lz4}};
    int n = 0;
    for (const auto& [compression, data] : chunks) {
      QVERIFY(data.size() < 100000);
      const std::string path = scratchFile("whole_" + std::to_string(n++) + ".mcap", mcapWithChunk(compression, records.size(), data));
      auto opened = openMcap(path);
      QVERIFY2(opened, opened ? "" : opened.error().c_str());
      QCOMPARE(int((*opened)->topics().size()), 1);
      auto message = (*opened)->message(0, 0);
      QVERIFY2(message, message ? "" : message.error().c_str());
      QVERIFY(*message == payload);
    }
  }

  void a_camera_info_declaring_more_coefficients_than_it_holds_is_refused() {
    // CDR, little-endian: header (stamp, frame id "c"), height, width, distortion model "plumb_bob",
    // then a D list declaring 1000 doubles with only 9 numbers behind it.
    std::string cdr("\x00\x01\x00\x00", 4);
    auto put32 = [&](std::uint32_t v) {
      while ((cdr.size() - 4) % 4) cdr.push_back('\0');
      cdr.append(reinterpret_cast<const char*>(&v), 4);
    };
    auto putString = [&](const std::string& s) {
      put32(std::uint32_t(s.size() + 1));
      cdr += s;
      cdr.push_back('\0');
    };
    put32(0), put32(0), putString("c"), put32(480), put32(640), putString("plumb_bob");
    put32(1000);
    while ((cdr.size() - 4) % 8) cdr.push_back('\0');
    for (int i = 0; i < 9; ++i) {
      const double k = 1.0;
      cdr.append(reinterpret_cast<const char*>(&k), 8);
    }
    auto info = decodeCameraInfoMessage("cdr", cdr, "info.mcap: message 1");
    QVERIFY(!info);
    QVERIFY2(info.error().find("info.mcap: message 1: the CDR CameraInfo is truncated or corrupt") == 0,
             info.error().c_str());
  }
};

GW_TEST_GUILESS_MAIN(DeclaredSizesTest)

}  // namespace declared_sizes_test

#include "declared_sizes_test.moc"
