// Images judged by their header before a decoder allocates what it declares (image_precheck.h):
// for each format imgcodecs opens, a small file declaring a frame over 8192 x 8192, or more than
// its bytes could hold, is refused as a broken image naming the file (through the one decoder of
// the sensors stage, and through gw::image, which then gives nothing); formats Groundwork does not
// read are refused by their signature, saying which it reads; real files of every format read
// still decode as OpenCV decodes them; the committed fuzz regressions are all refused.
#include "core/image_codecs.h"
#include "core/image_precheck.h"
#include "segmentation/mask_formats.h"
#include "sensors/image_decode.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QtTest>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace image_precheck_test {

using namespace gw;

namespace {

std::string scratch(const std::string& name) {
  std::filesystem::create_directories(test::scratchRoot());
  return test::scratchRoot() + "/" + name;
}

void writeFile(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void le16(std::string& s, unsigned v) { s += char(v & 0xFF), s += char((v >> 8) & 0xFF); }
void le32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += char((v >> (8 * i)) & 0xFF);
}
void be32(std::string& s, std::uint32_t v) {
  for (int i = 3; i >= 0; --i) s += char((v >> (8 * i)) & 0xFF);
}

// A little-endian classic TIFF of one or more directories, each {tag, type (3 SHORT, 4 LONG), value}
// with one value each, followed by 16 bytes of pixels.
struct TiffEntry {
  unsigned tag, type;
  std::uint32_t value;
};
std::string tiff(const std::vector<std::vector<TiffEntry>>& directories) {
  std::string s = std::string("II*\0", 4);
  le32(s, 8);
  for (std::size_t d = 0; d < directories.size(); ++d) {
    const auto& entries = directories[d];
    le16(s, unsigned(entries.size()));
    for (const auto& e : entries) {
      le16(s, e.tag), le16(s, e.type), le32(s, 1);
      if (e.type == 3) le16(s, e.value), le16(s, 0);
      else le32(s, e.value);
    }
    const std::size_t next = s.size() + 4 + 16;
    le32(s, d + 1 == directories.size() ? 0 : std::uint32_t(next));
    s += std::string(16, '\0');
  }
  return s;
}
std::vector<TiffEntry> tiffDirectory(std::uint32_t w, std::uint32_t h, unsigned bits = 8, unsigned compression = 1) {
  return {{256, 4, w}, {257, 4, h}, {258, 3, bits}, {259, 3, compression}, {262, 3, 1},
          {273, 4, 8}, {277, 3, 1}, {278, 4, h}, {279, 4, 16}};
}

std::string bmp(std::int32_t w, std::int32_t h, unsigned bits, unsigned compression) {
  std::string s = "BM";
  le32(s, 14 + 40 + 16), le32(s, 0), le32(s, 14 + 40);
  le32(s, 40), le32(s, std::uint32_t(w)), le32(s, std::uint32_t(h)), le16(s, 1), le16(s, bits), le32(s, compression);
  for (int i = 0; i < 5; ++i) le32(s, 0);
  return s + std::string(16, '\0');
}

// A real PNG with its IHDR's width and height replaced (the CRC is not checked before the size).
std::string pngDeclaring(std::uint32_t w, std::uint32_t h, int type) {
  std::vector<uchar> png;
  cv::imencode(".png", cv::Mat(8, 8, type, cv::Scalar::all(7)), png);
  std::string s(png.begin(), png.end());
  std::string size;
  be32(size, w), be32(size, h);
  s.replace(16, 8, size);
  return s;
}

// A real JPEG with its frame header's size replaced.
std::string jpegDeclaring(unsigned w, unsigned h) {
  std::vector<uchar> jpeg;
  cv::imencode(".jpg", cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), jpeg);
  std::size_t sof = 2;
  while (sof + 9 < jpeg.size() && !(jpeg[sof] == 0xFF && jpeg[sof + 1] == 0xC0)) ++sof;
  jpeg[sof + 5] = uchar(h >> 8), jpeg[sof + 6] = uchar(h), jpeg[sof + 7] = uchar(w >> 8), jpeg[sof + 8] = uchar(w);
  return {jpeg.begin(), jpeg.end()};
}

std::string regressionsDir() { return GW_SOURCE_DIR "/fuzz/regressions/image_decode"; }

}  // namespace

class ImagePrecheckTest : public QObject {
  Q_OBJECT

 private slots:
  void hostile_headers_are_refused_before_decoding_data() {
    QTest::addColumn<QByteArray>("bytes");
    QTest::addColumn<QString>("reason");  // a part of the refusal
    const auto row = [](const char* name, const std::string& bytes, const char* reason) {
      QTest::newRow(name) << QByteArray(bytes.data(), int(bytes.size())) << reason;
    };
    row("png 32000 x 32000", pngDeclaring(32000, 32000, CV_8UC3), "its PNG header declares 32000 x 32000 pixels, more than 8192 x 8192");
    row("png 8192 x 8192 16-bit RGBA in 100 bytes", pngDeclaring(8192, 8192, CV_16UC4), "could hold");
    row("jpeg 32000 x 32000", jpegDeclaring(32000, 32000), "its JPEG header declares 32000 x 32000 pixels");
    row("jpeg 8000 x 8000 in 700 bytes", jpegDeclaring(8000, 8000), "could hold");
    row("tiff 32000 x 32000", tiff({tiffDirectory(32000, 32000)}), "its TIFF header declares 32000 x 32000 pixels");
    row("tiff 8000 x 8000 of 64 bits deflated in 150 bytes", tiff({tiffDirectory(8000, 8000, 64, 8)}), "could hold");
    row("tiff uncompressed 1000 x 1000", tiff({tiffDirectory(1000, 1000)}), "could hold");
    row("tiff second directory huge", tiff({tiffDirectory(4, 4), tiffDirectory(20000, 20000, 16)}), "(directory 2)");
    auto tiled = tiffDirectory(64, 64, 8, 8);  // deflated: the frame itself fits in the bytes
    tiled.push_back({322, 4, 1u << 20}), tiled.push_back({323, 4, 1u << 20});
    row("tiff tiles of 2^20 x 2^20", tiff({tiled}), "declares tiles of 1048576 x 1048576 pixels");
    row("tiff 128-bit samples", tiff({tiffDirectory(64, 64, 128)}), "more than 64 bits");
    row("tiff fax compression", tiff({tiffDirectory(8000, 8000, 1, 4)}), "compression 4: not read");
    auto loop = tiff({tiffDirectory(4, 4)});
    loop.replace(8 + 2 + 9 * 12, 4, std::string("\x08\0\0\0", 4));  // the next directory is itself
    row("tiff directory loop", loop, "in a loop");
    row("tiff no width", tiff({{{257, 4, 10}, {258, 3, 8}}}), "no width or height");
    row("bmp 32000 x 32000", bmp(32000, 32000, 24, 0), "its BMP header declares 32000 x 32000 pixels");
    row("bmp 8000 x 8000 top-down in 70 bytes", bmp(8000, -8000, 32, 0), "could hold");
    row("bmp rle8 8000 x 8000 in 70 bytes", bmp(8000, 8000, 8, 1), "could hold");
    row("bmp 7 bits", bmp(10, 10, 7, 0), "7 bits per pixel");
    row("bmp png inside", bmp(10, 10, 24, 5), "compression 5: not read");
    row("pgm 32000 x 32000", "P5\n32000 32000\n255\n" + std::string(16, '\0'), "its PNM header declares 32000 x 32000 pixels");
    row("ppm 16-bit 8000 x 8000", "P6\n# made small\n8000 8000\n65535\n" + std::string(16, '\0'), "could hold");
    row("pbm text 8000 x 8000", "P1\n8000 8000\n0 1 0 1\n", "could hold");
    row("pbm binary 8000 x 8000", "P4 8000 8000\n" + std::string(16, '\0'), "could hold");
    row("pam 8000 x 8000 x 4", "P7\nWIDTH 8000\nHEIGHT 8000\nDEPTH 4\nMAXVAL 65535\nTUPLTYPE RGB_ALPHA\nENDHDR\n" + std::string(16, '\0'),
        "its PAM header declares 8000 x 8000 pixels");
    row("pfm 8000 x 8000", "PF\n8000 8000\n-1.0\n" + std::string(16, '\0'), "its PFM header declares 8000 x 8000 pixels");
    row("pgm maxval 0", "P5 10 10 0\n" + std::string(100, '\0'), "maximum sample value of 0");
    row("pgm endless comment", "P5\n#" + std::string(5000, 'x'), "not complete");
    row("webp", std::string("RIFF\x1e\0\0\0WEBPVP8X", 16) + std::string(20, '\xff'), "a WebP image: not a format Groundwork reads");
    row("jpeg 2000 codestream", std::string("\xff\x4f\xff\x51\0\x29", 6) + std::string(40, '\x7f'), "a JPEG 2000 image");
    row("jpeg 2000 file", std::string("\0\0\0\x0cjP  \r\n\x87\n", 12) + std::string(40, '\x7f'), "a JPEG 2000 image");
    row("openexr", std::string("\x76\x2f\x31\x01\x02\0\0\0", 8) + std::string(40, '\x7f'), "an OpenEXR image");
    row("radiance hdr", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 32000 +X 32000\n", "a Radiance HDR image");
    row("sun raster", std::string("\x59\xa6\x6a\x95\0\0\x7d\0\0\0\x7d\0\0\0\0\x18", 16) + std::string(16, '\0'), "a Sun raster image");
    row("gif", std::string("GIF89a\xff\xff\xff\xff\0\0\0;", 14), "a GIF image");
    row("dicom", std::string(128, '\0') + "DICM" + std::string(16, '\0'), "a DICOM image");
    row("bigtiff", std::string("II+\0\x08\0\0\0", 8) + std::string(16, '\0'), "a BigTIFF image");
    // Found by the long run: imgcodecs opens these with GDAL.
    row("nitf", "NITF02.10" + std::string(64, 'x'), "a NITF image");
    row("nsif", "NSIF01.00" + std::string(64, 'x'), "a NITF image");
    row("dted", std::string(140, 'x') + "DTED" + std::string(16, 'x'), "a DTED elevation file");
    // Found by the long mask_images run: FF D8 is no JPEG to imgcodecs without a third FF, and the
    // file went on to GDCM, which aborted the process.
    row("FF D8 FE then DICM at 128", std::string("\xff\xd8\xfe", 3) + std::string(125, '\0') + "DICM" + std::string(8, '\0'),
        "a DICOM image");
  }
  void hostile_headers_are_refused_before_decoding() {
    QFETCH(QByteArray, bytes);
    QFETCH(QString, reason);
    const auto* data = reinterpret_cast<const unsigned char*>(bytes.constData());
    const std::string why = image::precheckImageBytes(data, std::size_t(bytes.size()));
    QVERIFY2(why.find(reason.toStdString()) != std::string::npos, why.c_str());
    if (why.find("not a format") != std::string::npos)
      QVERIFY2(why.find(image::kFormatsRead) != std::string::npos, why.c_str());
    else
      QVERIFY2(why.rfind("broken image", 0) == 0 || why.find("not read") != std::string::npos, why.c_str());
    // Through gw::image: nothing, as a file no decoder takes.
    const cv::Mat buffer(1, int(bytes.size()), CV_8UC1, const_cast<char*>(bytes.constData()));
    QVERIFY(image::imdecode(buffer, cv::IMREAD_UNCHANGED).empty());
    // Through the sensors stage's one decoder, as a file and as a recording's compressed image:
    // the error names it and says why.
    const std::string path = scratch("hostile.img");
    writeFile(path, bytes.toStdString());
    QVERIFY(image::imread(path, cv::IMREAD_COLOR).empty());
    auto file = sensors::decodeImageFile(path, cv::IMREAD_UNCHANGED);
    QVERIFY(!file.ok());
    QCOMPARE(QString::fromStdString(file.error()), QString::fromStdString(path + ": " + why));
    auto inBag = sensors::decodeImageBytes(bytes.toStdString(), cv::IMREAD_COLOR, "bag.bag: /camera/image/compressed message 3");
    QVERIFY(!inBag.ok());
    QVERIFY2(inBag.error().find("message 3: " + why) != std::string::npos, inBag.error().c_str());
  }

  void a_mask_folder_names_the_broken_image() {
    const std::string folder = scratch("masks");
    std::filesystem::create_directories(folder);
    const std::string mask = folder + "/mug.png";
    writeFile(mask, pngDeclaring(30000, 30000, CV_8UC1));
    auto masks = segmentation::readMaskFolder(folder, 640, 480);
    QVERIFY(!masks.ok());
    QVERIFY2(masks.error().find(mask + ": broken image: its PNG header declares 30000 x 30000") != std::string::npos,
             masks.error().c_str());
  }

  void real_images_of_every_format_read_still_decode() {
    cv::Mat colour(37, 53, CV_8UC3), grey8(37, 53, CV_8UC1), grey16(37, 53, CV_16UC1), depth(37, 53, CV_32FC1);
    cv::randu(colour, 0, 255), cv::randu(grey8, 0, 255), cv::randu(grey16, 0, 65535), cv::randu(depth, 0.1f, 5.0f);
    struct Case {
      const char* ext;
      cv::Mat image;
    };
    const std::vector<Case> cases = {{".png", colour},   {".png", grey16},  {".jpg", colour}, {".tiff", colour},
                                     {".tiff", grey16},  {".tiff", depth},  {".bmp", colour}, {".ppm", colour},
                                     {".pgm", grey16},   {".pbm", grey8},  {".pam", colour}, {".pfm", depth}};
    for (const auto& c : cases) {
      std::vector<uchar> bytes;
      if (!cv::imencode(c.ext, c.image, bytes)) QFAIL(c.ext);
      const std::string why = image::precheckImageBytes(bytes.data(), bytes.size());
      QVERIFY2(why.empty(), (std::string(c.ext) + ": " + why).c_str());
      const cv::Mat ours = image::imdecode(bytes, cv::IMREAD_UNCHANGED);
      const cv::Mat theirs = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
      QVERIFY2(!ours.empty() && ours.size() == theirs.size() && ours.type() == theirs.type(), c.ext);
      QCOMPARE(cv::norm(ours, theirs, cv::NORM_INF), 0.0);
    }
    // A TIFF compressed with LZW (OpenCV's default) at 1000 x 1000 of one value: far smaller than its
    // raster, within what LZW can hold.
    std::vector<uchar> flat;
    QVERIFY(cv::imencode(".tiff", cv::Mat(1000, 1000, CV_8UC1, cv::Scalar(9)), flat));
    QVERIFY(flat.size() < 100000);
    QVERIFY2(image::precheckImageBytes(flat.data(), flat.size()).empty(), std::to_string(flat.size()).c_str());
    // Bytes of no known signature go on to the decoders, which decode nothing.
    const std::string noise = "just some text, not an image";
    QVERIFY(image::precheckImageBytes(reinterpret_cast<const unsigned char*>(noise.data()), noise.size()).empty());
  }

  void every_committed_image_regression_is_refused() {
    int files = 0;
    for (const auto& entry : std::filesystem::directory_iterator(regressionsDir())) {
      const std::string bytes = readFile(entry.path().string()).substr(1);  // the harness's first byte picks a depth scale
      auto decoded = sensors::decodeImageBytes(bytes, cv::IMREAD_UNCHANGED, entry.path().filename().string());
      QVERIFY2(!decoded.ok(), entry.path().c_str());
      const bool refused = decoded.error().find("broken image") != std::string::npos ||
                           decoded.error().find("not a format Groundwork reads") != std::string::npos ||
                           decoded.error().find(": not read") != std::string::npos;
      QVERIFY2(refused, decoded.error().c_str());
      ++files;
    }
    QVERIFY2(files >= 30, std::to_string(files).c_str());
  }
};

GW_TEST_GUILESS_MAIN(ImagePrecheckTest)

}  // namespace image_precheck_test

#include "image_precheck_test.moc"
