// The image the VLM gets: PNG or JPEG by a setting, encoded once per frame (the scene state keeps
// the encoding until the annotated image is drawn anew), and converted between the two for `plan`.
#include "document/prompt_image.h"
#include "document/scene_state.h"
#include "sensors/pcd_input.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace prompt_image_test {

using namespace gw;

namespace {

std::shared_ptr<document::SceneState> mugScene() {
  auto frame = sensors::loadOrganizedPcd(GW_DATA_DIR "/pcd/table_scene_mug_stereo_textured.pcd");
  if (!frame) return nullptr;
  segmentation::TabletopSegmenter segmenter;
  auto perceived = perception::runPerception(std::move(*frame), {}, segmenter, perception::PerceptionOptions{});
  if (!perceived) return nullptr;
  auto state = document::SceneState::create(std::move(*perceived));
  return state ? *state : nullptr;
}

cv::Mat decoded(const models::ChatImage& image) {
  const std::vector<uchar> bytes(image.bytes.begin(), image.bytes.end());
  return cv::imdecode(bytes, cv::IMREAD_COLOR);
}

}  // namespace

class PromptImageTest : public QObject {
  Q_OBJECT

 private slots:
  void formats_are_parsed_by_name() {
    QVERIFY(document::parseImageFormat("png").ok());
    QVERIFY(*document::parseImageFormat("jpeg") == document::ImageFormat::Jpeg);
    QVERIFY(*document::parseImageFormat("jpg") == document::ImageFormat::Jpeg);
    const auto bad = document::parseImageFormat("webp");
    QVERIFY(!bad.ok());
    QVERIFY2(bad.error().find("png or jpeg") != std::string::npos, bad.error().c_str());
    QVERIFY(!document::encodeChatImage(cv::Mat(), document::ImageFormat::Png).ok());
  }

  void the_scene_sends_png_or_jpeg_of_the_annotated_image() {
    auto scene = mugScene();
    QVERIFY(scene);
    const cv::Mat& annotated = scene->perception().annotated;
    const auto png = scene->promptImages(document::ImageFormat::Png);
    const auto jpeg = scene->promptImages(document::ImageFormat::Jpeg);
    QVERIFY(png.ok() && jpeg.ok());
    QCOMPARE(png->size(), std::size_t(1));
    QCOMPARE(png->front().mimeType, std::string("image/png"));
    QCOMPARE(jpeg->front().mimeType, std::string("image/jpeg"));
    QVERIFY(png->front().bytes.rfind("\x89PNG", 0) == 0);
    QVERIFY(jpeg->front().bytes.rfind("\xFF\xD8", 0) == 0);
    QVERIFY(jpeg->front().bytes.size() * 2 < png->front().bytes.size());  // 150 against 400 kB here
    // PNG is the image itself; JPEG is close to it (the point cloud's speckle costs it most).
    QCOMPARE(cv::norm(decoded(png->front()), annotated, cv::NORM_INF), 0.0);
    const double meanError = cv::norm(decoded(jpeg->front()), annotated, cv::NORM_L1) / static_cast<double>(annotated.total()) / 3;
    QVERIFY2(meanError < 16.0, qPrintable(QString("JPEG's mean error %1 grey levels").arg(meanError)));
    // The same frame asked again gives the same bytes; a named object redraws the image, and
    // the next encoding shows the new name.
    QCOMPARE(scene->promptImages(document::ImageFormat::Jpeg)->front().bytes, jpeg->front().bytes);
    QVERIFY(scene->renameObject(0, "cup", false).ok());
    const auto renamed = scene->promptImages(document::ImageFormat::Png);
    QVERIFY(renamed->front().bytes != png->front().bytes);
    QCOMPARE(cv::norm(decoded(renamed->front()), scene->perception().annotated, cv::NORM_INF), 0.0);
  }

  void an_image_is_converted_once_between_the_formats() {
    cv::Mat bgr(60, 80, CV_8UC3, cv::Scalar(40, 120, 200));
    cv::circle(bgr, {40, 30}, 12, cv::Scalar(255, 255, 255), -1);
    const auto png = document::encodeChatImage(bgr, document::ImageFormat::Png);
    QVERIFY(png.ok());
    const auto same = document::convertChatImage(*png, document::ImageFormat::Png);
    QCOMPARE(same->bytes, png->bytes);
    const auto jpeg = document::convertChatImage(*png, document::ImageFormat::Jpeg);
    QVERIFY(jpeg.ok());
    QCOMPARE(jpeg->mimeType, std::string("image/jpeg"));
    QCOMPARE(decoded(*jpeg).size(), bgr.size());
    models::ChatImage broken;
    broken.mimeType = "image/png";
    broken.bytes = "not an image";
    QVERIFY(!document::convertChatImage(broken, document::ImageFormat::Jpeg).ok());
  }
};

GW_TEST_GUILESS_MAIN(PromptImageTest)

}  // namespace prompt_image_test

#include "prompt_image_test.moc"
