// core/png_codec.h against OpenCV's imgcodecs (linked into this test, as libpng's PNG): what one
// writes the other reads back to the same pixels, for each image type and reading flag the
// project uses; broken files give an empty image; forms not handled here are declined, and
// gw::image's functions then give what imgcodecs gives.
#include "core/image_codecs.h"
#include "core/png_codec.h"

#include <opencv2/imgcodecs.hpp>

#include <QTemporaryDir>
#include <QtTest>

#include <cstring>

#include <zlib.h>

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

  void formsNotHandledHereAreDeclined() {
    // Interlaced and palette files come from OpenCV only as it writes them (no interlacing, no
    // palette), so they are built here from a written file: IHDR's interlace byte set.
    auto bytes = openCvPng(randomImage(CV_8UC1));
    bytes[8 + 8 + 12] = 1;  // signature, length and type, then width, height, depth, colour type, methods
    const uLong crc = crc32(0L, bytes.data() + 12, 4 + 13);
    for (int k = 0; k < 4; ++k) bytes[29 + k] = uchar(crc >> (24 - 8 * k));
    QVERIFY(!gw::image::png::decode(bytes.data(), bytes.size(), cv::IMREAD_UNCHANGED));
    // imgcodecs decides (here: the rows are not laid out as interlaced ones, so both refuse it).
    QCOMPARE(gw::image::imdecode(bytes, cv::IMREAD_UNCHANGED).empty(), cv::imdecode(bytes, cv::IMREAD_UNCHANGED).empty());
    // Bilevel writing and other parameters, float and two-channel images go to imgcodecs.
    QVERIFY(!gw::image::png::encode(randomImage(CV_8UC1), {cv::IMWRITE_PNG_BILEVEL, 1}));
    QVERIFY(!gw::image::png::encode(cv::Mat(4, 4, CV_32FC1, cv::Scalar(1)), {}));
    QVERIFY(!gw::image::png::encode(cv::Mat(4, 4, CV_8UC2, cv::Scalar(1)), {}));
    QVERIFY(!gw::image::png::encode(cv::Mat(), {}));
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

QTEST_GUILESS_MAIN(PngCodecTest)
#include "png_codec_test.moc"
