// core/png_codec.h against OpenCV's imgcodecs (linked into this test, as libpng's PNG): what one
// writes the other reads back to the same pixels, for each image type and reading flag the
// project uses, and every PNG form libpng writes (palette, transparency, 1 to 16 bits, interlaced)
// reads as OpenCV reads it; written files are OpenCV's byte for byte; broken files give an empty
// image; forms not handled here are declined, and gw::image's functions then give what imgcodecs
// gives.
#include "core/image_codecs.h"
#include "core/png_codec.h"
#include "support/test_main.h"

#include <opencv2/imgcodecs.hpp>

#include <QTemporaryDir>
#include <QtTest>

#include <cstring>
#include <fstream>

#include <png.h>

#include <csetjmp>

namespace png_codec_test {

namespace {

cv::Mat randomImage(int type, int rows = 37, int cols = 53) {
  cv::Mat m(rows, cols, type);
  cv::RNG rng(uint64(type) * 7919 + 17);
  if (CV_MAT_DEPTH(type) == CV_16U) rng.fill(m, cv::RNG::UNIFORM, 0, 65536);
  else rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  // A smooth band too, so that the filters other than None and Sub win some rows.
  for (int y = 0; y < rows / 2; ++y) m.row(y).setTo(cv::Scalar::all(y * 3));
  return m;
}

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0;
}

std::vector<uchar> openCvPng(const cv::Mat& m, const std::vector<int>& params = {}) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", m, bytes, params)) qFatal("OpenCV could not encode the reference PNG");
  return bytes;
}

struct Written {
  std::vector<uchar> bytes;
};
void appendWritten(png_structp png, png_bytep data, png_size_t n) {
  auto* w = static_cast<Written*>(png_get_io_ptr(png));
  w->bytes.insert(w->bytes.end(), data, data + n);
}
void noFlush(png_structp) {}

// A 29 x 19 file of the given PNG form, written by libpng (pixels from a fixed pattern).
std::vector<uchar> libpngFile(int colourType, int bitDepth, bool interlaced, bool transparency) {
  const int w = 29, h = 19;
  const int samples = colourType == PNG_COLOR_TYPE_GRAY || colourType == PNG_COLOR_TYPE_PALETTE ? 1
                      : colourType == PNG_COLOR_TYPE_GRAY_ALPHA                                 ? 2
                      : colourType == PNG_COLOR_TYPE_RGB                                        ? 3
                                                                                                : 4;
  const std::size_t rowBytes = (std::size_t(w) * samples * bitDepth + 7) / 8;
  std::vector<std::vector<uchar>> rows(h, std::vector<uchar>(rowBytes));
  cv::RNG rng(uint64(colourType * 100 + bitDepth));
  for (auto& row : rows)
    for (auto& b : row) b = uchar(rng.uniform(0, 256));
  Written out;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return {};
  }
  png_set_write_fn(png, &out, appendWritten, noFlush);
  png_set_IHDR(png, info, w, h, bitDepth, colourType, interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_color palette[256];
  png_byte alpha[256];
  for (int i = 0; i < 256; ++i) {
    palette[i] = png_color{png_byte(i), png_byte(255 - i), png_byte(i * 7)};
    alpha[i] = png_byte(i * 3);
  }
  if (colourType == PNG_COLOR_TYPE_PALETTE) png_set_PLTE(png, info, palette, 1 << bitDepth);
  if (transparency) {
    png_color_16 key{};
    key.gray = png_uint_16(1);
    key.red = key.green = key.blue = png_uint_16(1);
    png_set_tRNS(png, info, alpha, colourType == PNG_COLOR_TYPE_PALETTE ? (1 << bitDepth) : 0,
                 colourType == PNG_COLOR_TYPE_PALETTE ? nullptr : &key);
  }
  png_write_info(png, info);
  std::vector<png_bytep> pointers;
  for (auto& row : rows) pointers.push_back(row.data());
  png_write_image(png, pointers.data());
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return out.bytes;
}

}  // namespace

class PngCodecTest : public QObject {
  Q_OBJECT
 private slots:
  void writtenFilesReadBackInOpenCv_data() {
    QTest::addColumn<int>("type");
    QTest::addColumn<int>("level");
    for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3, CV_16UC4})
      for (int level : {-1, 0, 3, 9})
        QTest::addRow("type %d level %d", type, level) << type << level;
  }
  void writtenFilesReadBackInOpenCv() {
    QFETCH(int, type);
    QFETCH(int, level);
    const cv::Mat image = randomImage(type);
    const std::vector<int> params = level < 0 ? std::vector<int>{} : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, level};
    const auto file = gw::image::png::encode(image, params);
    QVERIFY(file);
    QVERIFY(same(cv::imdecode(*file, cv::IMREAD_UNCHANGED), image));
    // A view into a larger image (rows not contiguous) is written as its own pixels.
    cv::Mat big = randomImage(type, 60, 80);
    const cv::Mat view = big(cv::Rect(5, 7, 31, 23));
    const auto viewFile = gw::image::png::encode(view, params);
    QVERIFY(viewFile);
    QVERIFY(same(cv::imdecode(*viewFile, cv::IMREAD_UNCHANGED), view));
  }

  void openCvFilesReadHereAsOpenCvReadsThem_data() {
    QTest::addColumn<int>("type");
    QTest::addColumn<int>("flags");
    for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3})
      for (int flags : {int(cv::IMREAD_UNCHANGED), int(cv::IMREAD_COLOR), int(cv::IMREAD_GRAYSCALE),
                        int(cv::IMREAD_ANYDEPTH), int(cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR)})
        QTest::addRow("type %d flags %d", type, flags) << type << flags;
  }
  void openCvFilesReadHereAsOpenCvReadsThem() {
    QFETCH(int, type);
    QFETCH(int, flags);
    const cv::Mat image = randomImage(type);
    for (int level : {-1, 9}) {
      const auto bytes = openCvPng(image, level < 0 ? std::vector<int>{} : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, level});
      const cv::Mat expected = cv::imdecode(bytes, flags);
      const auto mine = gw::image::png::decode(bytes.data(), bytes.size(), flags);
      if (mine) QVERIFY2(same(*mine, expected), "decoded differently from OpenCV");
      // Whatever this declines, gw::image::imdecode hands to imgcodecs: the same result either way.
      QVERIFY(same(gw::image::imdecode(bytes, flags), expected));
    }
    // The common cases are not declined.
    const int depth = CV_MAT_DEPTH(type), channels = CV_MAT_CN(type);
    const auto bytes = openCvPng(image);
    if (flags == cv::IMREAD_UNCHANGED || (flags == cv::IMREAD_COLOR && depth == CV_8U) ||
        (flags == cv::IMREAD_ANYDEPTH && channels == 1))
      QVERIFY(gw::image::png::decode(bytes.data(), bytes.size(), flags));
  }

  void brokenFilesGiveAnEmptyImage() {
    const auto good = openCvPng(randomImage(CV_8UC3));
    const cv::Mat ok = *gw::image::png::decode(good.data(), good.size(), cv::IMREAD_COLOR);
    QVERIFY(!ok.empty());
    // Cut short: in the image data, and before the end chunk.
    for (std::size_t keep : {good.size() / 2, good.size() - 12, std::size_t(40)}) {
      const auto cut = gw::image::png::decode(good.data(), keep, cv::IMREAD_COLOR);
      QVERIFY(cut && cut->empty());
    }
    // One flipped bit in the image data: the chunk's CRC no longer matches.
    auto flipped = good;
    flipped[good.size() / 2] ^= 0x10;
    const auto bad = gw::image::png::decode(flipped.data(), flipped.size(), cv::IMREAD_COLOR);
    QVERIFY(bad && bad->empty());
    // Not a PNG at all: declined (imgcodecs decides what it is).
    const char text[] = "not an image";
    QVERIFY(!gw::image::png::decode(reinterpret_cast<const uchar*>(text), sizeof text, cv::IMREAD_COLOR));
    QVERIFY(!gw::image::png::isPng(reinterpret_cast<const uchar*>(text), sizeof text));
  }

  void everyPngFormReadAsOpenCvReadsIt_data() {
    QTest::addColumn<int>("colourType");
    QTest::addColumn<int>("bitDepth");
    QTest::addColumn<bool>("interlaced");
    QTest::addColumn<bool>("transparency");
    struct Form {
      int colourType, bitDepth;
    };
    for (const Form f : {Form{PNG_COLOR_TYPE_GRAY, 1}, Form{PNG_COLOR_TYPE_GRAY, 4}, Form{PNG_COLOR_TYPE_GRAY, 8},
                         Form{PNG_COLOR_TYPE_GRAY, 16}, Form{PNG_COLOR_TYPE_GRAY_ALPHA, 8},
                         Form{PNG_COLOR_TYPE_GRAY_ALPHA, 16}, Form{PNG_COLOR_TYPE_PALETTE, 2},
                         Form{PNG_COLOR_TYPE_PALETTE, 8}, Form{PNG_COLOR_TYPE_RGB, 8}, Form{PNG_COLOR_TYPE_RGB_ALPHA, 16}})
      for (bool interlaced : {false, true})
        for (bool transparency : {false, true}) {
          if (transparency && (f.colourType & PNG_COLOR_MASK_ALPHA)) continue;
          QTest::addRow("type %d depth %d%s%s", f.colourType, f.bitDepth, interlaced ? " interlaced" : "",
                        transparency ? " tRNS" : "")
              << f.colourType << f.bitDepth << interlaced << transparency;
        }
  }
  void everyPngFormReadAsOpenCvReadsIt() {
    // OpenCV writes none of these forms; libpng (which OpenCV reads them with) writes them here.
    QFETCH(int, colourType);
    QFETCH(int, bitDepth);
    QFETCH(bool, interlaced);
    QFETCH(bool, transparency);
    const auto bytes = libpngFile(colourType, bitDepth, interlaced, transparency);
    QVERIFY(!bytes.empty());
    for (int flags : {int(cv::IMREAD_UNCHANGED), int(cv::IMREAD_COLOR), int(cv::IMREAD_GRAYSCALE),
                      int(cv::IMREAD_ANYDEPTH), int(cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR), int(cv::IMREAD_ANYCOLOR)}) {
      const cv::Mat expected = cv::imdecode(bytes, flags);
      QVERIFY(!expected.empty());
      const auto mine = gw::image::png::decode(bytes.data(), bytes.size(), flags);
      QVERIFY2(mine, "a PNG form was declined");
      QVERIFY2(same(*mine, expected), qPrintable(QStringLiteral("flags %1: decoded differently from OpenCV").arg(flags)));
    }
  }

  void formsNotHandledHereAreDeclined() {
    // Reduced sizes are imgcodecs' (declined, and gw::image gives what imgcodecs gives).
    const auto bytes = openCvPng(randomImage(CV_8UC3));
    QVERIFY(!gw::image::png::decode(bytes.data(), bytes.size(), cv::IMREAD_REDUCED_COLOR_2));
    QVERIFY(same(gw::image::imdecode(bytes, cv::IMREAD_REDUCED_COLOR_2), cv::imdecode(bytes, cv::IMREAD_REDUCED_COLOR_2)));
    // Bilevel writing and other parameters, float and two-channel images go to imgcodecs.
    QVERIFY(!gw::image::png::encode(randomImage(CV_8UC1), {cv::IMWRITE_PNG_BILEVEL, 1}));
    QVERIFY(!gw::image::png::encode(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1)), {}));
    QVERIFY(!gw::image::png::encode(cv::Mat(4, 4, CV_8UC2, cv::Scalar(1)), {}));
    QVERIFY(!gw::image::png::encode(cv::Mat(), {}));
  }

  void writtenBytesAreOpenCvs() {
    // The same libpng settings as OpenCV's encoder: the same file, byte for byte.
    for (int type : {CV_8UC1, CV_8UC3, CV_8UC4, CV_16UC1, CV_16UC3})
      for (const std::vector<int>& params : {std::vector<int>{}, std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 6},
                                             std::vector<int>{cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_FILTERED}}) {
        const cv::Mat image = randomImage(type);
        const auto mine = gw::image::png::encode(image, params);
        QVERIFY(mine);
        QVERIFY(*mine == openCvPng(image, params));
      }
  }

  void jpegsDeclaringMoreThanTheyHoldAreRefusedBeforeDecoding() {
    // A JPEG's frame header is believed by imgcodecs, which allocates the whole frame first: a
    // small file declaring 32768 x 32768 would cost 3 GB. gw::image refuses it as a broken image.
    std::vector<uchar> jpeg;
    QVERIFY(cv::imencode(".jpg", randomImage(CV_8UC3), jpeg));
    QCOMPARE(gw::image::imdecode(jpeg, cv::IMREAD_COLOR).size(), cv::Size(53, 37));
    std::size_t sof = 2;
    while (sof + 9 < jpeg.size() && !(jpeg[sof] == 0xFF && jpeg[sof + 1] == 0xC0)) ++sof;
    QVERIFY(sof + 9 < jpeg.size());
    jpeg[sof + 5] = 0x80, jpeg[sof + 6] = 0x00, jpeg[sof + 7] = 0x80, jpeg[sof + 8] = 0x00;
    QVERIFY(gw::image::imdecode(jpeg, cv::IMREAD_COLOR).empty());
    QTemporaryDir dir;
    const std::string path = dir.filePath(QStringLiteral("huge.jpg")).toStdString();
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(jpeg.data()), std::streamsize(jpeg.size()));
    QVERIFY(gw::image::imread(path, cv::IMREAD_COLOR).empty());
  }

  void filesWrittenAndReadThroughGwImage() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    for (int type : {CV_8UC3, CV_16UC1}) {
      const cv::Mat image = randomImage(type);
      const std::string path = dir.filePath(QStringLiteral("image_%1.PNG").arg(type)).toStdString();
      QVERIFY(gw::image::imwrite(path, image));
      QVERIFY(same(cv::imread(path, cv::IMREAD_UNCHANGED), image));
      QVERIFY(same(gw::image::imread(path, cv::IMREAD_UNCHANGED), image));
      std::vector<uchar> encoded;
      QVERIFY(gw::image::imencode(".png", image, encoded));
      QVERIFY(same(cv::imdecode(encoded, cv::IMREAD_UNCHANGED), image));
    }
    // A folder that does not exist: false, as cv::imwrite.
    QVERIFY(!gw::image::imwrite(dir.filePath(QStringLiteral("no/such/folder/x.png")).toStdString(), randomImage(CV_8UC1)));
    // A JPEG still goes through imgcodecs.
    const std::string jpeg = dir.filePath(QStringLiteral("image.jpg")).toStdString();
    QVERIFY(gw::image::imwrite(jpeg, randomImage(CV_8UC3)));
    QCOMPARE(gw::image::imread(jpeg, cv::IMREAD_COLOR).size(), cv::Size(53, 37));
  }
};

GW_TEST_GUILESS_MAIN(PngCodecTest)

}  // namespace png_codec_test

#include "png_codec_test.moc"
