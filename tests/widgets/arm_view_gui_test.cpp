// The simulated arm in the 3D view: its shapes without VTK (link cylinders between the Panda's
// frame origins, fingers the gripper opening apart, the held object), screenshots of the mug
// scene with the Panda at home and mid-way through the offline planner's pick (against
// tests/widgets/references/ with a tolerance; GW_UPDATE_REFERENCES=1 regenerates them), and what
// following a running arm costs: the cloud is never rebuilt, the camera never moves.
#include "robot/approval.h"
#include "robot/arm_model.h"
#include "robot/sim_arm.h"
#include "scene3d/scene_view.h"
#include "support/gui_support.h"
#include "support/test_main.h"

#include <QApplication>
#include <QtTest/QtTest>

#include <algorithm>
#include <cmath>
#include <memory>

namespace arm_view_gui_test {

using namespace gw;
using document::ArmSegment;

namespace {

const QString kTask = QStringLiteral("pick up the mug and place it 20 cm to the left");
constexpr double kTick = 1.0 / 30;  // the GUI's timer runs the arm at about 30 frames a second
constexpr int kMaxTicks = 30 * 120;

std::shared_ptr<const robot::ArmModel> panda() {
  static const auto model = std::make_shared<const robot::ArmModel>(robot::ArmModel::panda());
  return model;
}

std::vector<ArmSegment> partsOf(const std::vector<ArmSegment>& all, ArmSegment::Part part) {
  std::vector<ArmSegment> out;
  for (const auto& s : all)
    if (s.part == part) out.push_back(s);
  return out;
}

QImage shot(QWidget& w) {
  w.show();
  if (!QTest::qWaitForWindowExposed(&w)) qWarning("the widget was not exposed");
  QApplication::processEvents();
  return w.grab().toImage();
}

// A simulated Panda running the workbench's plan under a granted approval.
struct Run {
  robot::ExecutionAuthority authority;
  plan::Plan plan;
  std::unique_ptr<robot::SimulatedArm> arm;
  std::string failure;  // a StepFailed / Stopped / Refused message, if one came

  bool advance() {
    for (const auto& e : arm->advance(kTick))
      if (e.kind == robot::ExecutionEvent::Kind::StepFailed || e.kind == robot::ExecutionEvent::Kind::Stopped ||
          e.kind == robot::ExecutionEvent::Kind::Refused)
        failure = e.message;
    return failure.empty();
  }
};

}  // namespace

class ArmViewTest : public QObject {
  Q_OBJECT

 private slots:
  void initTestCase();
  void link_cylinders_run_between_the_panda_link_frame_origins();
  void joints_are_spheres_between_links_and_shared_origins_count_once();
  void fingers_are_the_gripper_opening_apart_data();
  void fingers_are_the_gripper_opening_apart();
  void the_open_simulated_hand_has_its_fingers_8_cm_apart();
  void a_held_object_is_its_extent_at_the_held_position_or_else_a_sphere();
  void bad_frames_give_fewer_shapes_and_never_crash();
  void scene_view_with_the_panda_at_home_matches_its_reference();
  void scene_view_mid_pick_holding_the_mug_matches_its_reference();
  void following_the_arm_30_times_keeps_the_cloud_and_the_camera();
  void the_current_step_rings_its_waypoint_and_survives_new_geometry();
  void a_burst_of_scenes_builds_the_cloud_once_for_the_picture_that_shows_the_last();

 private:
  std::unique_ptr<ui::Workbench> wb_;
  document::SceneGeometry geometry_;

  std::unique_ptr<Run> startRun() const;
  // Runs until `done` holds for the arm's state; false (with the reason in the log) when the run
  // failed or ended first.
  template <typename Done>
  bool runUntil(Run& run, Done done) const;
  std::unique_ptr<ui::SceneView> sceneView() const;
};

void ArmViewTest::initTestCase() {
  wb_ = std::make_unique<ui::Workbench>(test::testSettings());
  QVERIFY(test::openAndWait(*wb_, {test::sampleScene()}));
  QVERIFY(wb_->loop().run(kTask));
  QVERIFY(wb_->waitUntilIdle(120000));
  QVERIFY(!wb_->plan().draft().empty());
  geometry_ = document::sceneGeometry(wb_->scene().current().get(), &wb_->plan().draft());
  QVERIFY(!geometry_.path.empty());
}

std::unique_ptr<Run> ArmViewTest::startRun() const {
  auto run = std::make_unique<Run>();
  run->plan = wb_->plan().draft().toPlan();
  auto approval = robot::makeApproval(run->plan, "mug scene", test::sampleScene().toStdString(), "tester");
  if (!approval) return nullptr;
  run->authority.grant(approval.value());
  run->arm = std::make_unique<robot::SimulatedArm>(panda(), wb_->scene().current()->planScene());
  if (!run->arm->start(run->plan, approval.value().id, run->authority)) return nullptr;
  return run;
}

template <typename Done>
bool ArmViewTest::runUntil(Run& run, Done done) const {
  for (int tick = 0; tick < kMaxTicks; ++tick) {
    if (done(run.arm->state())) return true;
    if (!run.advance() || !run.arm->running()) break;
  }
  qWarning("the run ended first: %s", run.failure.empty() ? "finished" : run.failure.c_str());
  return false;
}

std::unique_ptr<ui::SceneView> ArmViewTest::sceneView() const {
  auto view = std::make_unique<ui::SceneView>();
  view->resize(720, 560);
  view->setGeometry3D(geometry_, wb_->scene().current()->frame().cameraToBase, true);
  return view;
}

void ArmViewTest::link_cylinders_run_between_the_panda_link_frame_origins() {
  const auto frames = panda()->linkFrames(panda()->home());
  QCOMPARE(frames.size(), std::size_t(11));  // base, link 1..7, flange, hand, tcp
  document::ArmGlyph glyph;
  glyph.linkFrames = frames;
  const auto links = partsOf(document::armSegments(glyph), ArmSegment::Part::Link);
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> expected;
  for (std::size_t i = 0; i + 1 < frames.size(); ++i)
    if ((frames[i + 1].translation() - frames[i].translation()).norm() > 1e-6)
      expected.emplace_back(frames[i].translation(), frames[i + 1].translation());
  // link 2 shares link 1's origin, link 6 link 5's and the hand the flange's (DH a = d = 0).
  QCOMPARE(expected.size(), std::size_t(7));
  QCOMPARE(links.size(), expected.size());
  double total = 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    QCOMPARE(links[i].shape, ArmSegment::Shape::Cylinder);
    QVERIFY((links[i].from - expected[i].first).norm() < 1e-12);
    QVERIFY((links[i].to - expected[i].second).norm() < 1e-12);
    QVERIFY(std::fabs((links[i].to - links[i].from).norm() - (expected[i].second - expected[i].first).norm()) < 1e-12);
    QVERIFY(links[i].radius > 0.005 && links[i].radius < 0.1);
    total += (links[i].to - links[i].from).norm();
  }
  QVERIFY(links.front().from.norm() < 1e-12);                                // on the base
  QVERIFY((links.back().to - frames.back().translation()).norm() < 1e-12);  // at the tcp
  QVERIFY(links.front().radius > links.back().radius);
  // Panda: 0.333 + 0.316 + 0.0825 + |(-0.0825, 0.384)| + 0.088 + 0.107 + 0.1034
  const double panda = 0.333 + 0.316 + 0.0825 + std::hypot(0.0825, 0.384) + 0.088 + 0.107 + 0.1034;
  QVERIFY2(std::fabs(total - panda) < 1e-9, qPrintable(QString::number(total)));
}

void ArmViewTest::joints_are_spheres_between_links_and_shared_origins_count_once() {
  document::ArmGlyph glyph;
  glyph.linkFrames = panda()->linkFrames(panda()->home());
  const auto all = document::armSegments(glyph);
  const auto joints = partsOf(all, ArmSegment::Part::Joint);
  QCOMPARE(joints.size(), std::size_t(6));  // links 1, 3, 4, 5, 7 and the flange
  const auto links = partsOf(all, ArmSegment::Part::Link);
  for (const auto& j : joints) {
    QCOMPARE(j.shape, ArmSegment::Shape::Sphere);
    bool onALink = false;
    for (const auto& l : links) onALink = onALink || (l.from - j.from).norm() < 1e-9 || (l.to - j.from).norm() < 1e-9;
    QVERIFY(onALink);
  }
  for (std::size_t i = 1; i < joints.size(); ++i) QVERIFY((joints[i].from - joints[i - 1].from).norm() > 1e-3);
}

void ArmViewTest::fingers_are_the_gripper_opening_apart_data() {
  QTest::addColumn<double>("opening");
  QTest::addColumn<double>("expectedGap");
  QTest::newRow("open hand") << 0.08 << 0.08;
  QTest::newRow("on the mug") << 0.05 << 0.05;
  QTest::newRow("closed") << 0.0 << 0.0;
  QTest::newRow("negative is closed") << -0.02 << 0.0;
  QTest::newRow("not a number is closed") << std::nan("") << 0.0;
}

void ArmViewTest::fingers_are_the_gripper_opening_apart() {
  QFETCH(double, opening);
  QFETCH(double, expectedGap);
  document::ArmGlyph glyph;
  glyph.linkFrames = panda()->linkFrames(panda()->home());
  glyph.gripperOpening = opening;
  const auto fingers = partsOf(document::armSegments(glyph), ArmSegment::Part::Finger);
  QCOMPARE(fingers.size(), std::size_t(2));
  const Eigen::Isometry3d tcp = glyph.linkFrames.back();
  const Eigen::Vector3d y = tcp.linear().col(1), z = tcp.linear().col(2);
  const double y0 = (fingers[0].pose.translation() - tcp.translation()).dot(y);
  const double y1 = (fingers[1].pose.translation() - tcp.translation()).dot(y);
  const double gap = std::fabs(y1 - y0) - fingers[0].size.y();
  QVERIFY2(std::fabs(gap - expectedGap) < 1e-12, qPrintable(QString::number(gap)));
  QVERIFY(std::fabs(y0 + y1) < 1e-12);  // either side of the tcp
  for (const auto& f : fingers) {
    QCOMPARE(f.shape, ArmSegment::Shape::Box);
    // The fingertips end at the tcp and the fingers point along its z axis.
    QVERIFY(std::fabs((f.pose.translation() - tcp.translation()).dot(z) + f.size.z() / 2) < 1e-12);
    QVERIFY((f.pose.linear() - tcp.linear()).norm() < 1e-12);
  }
}

void ArmViewTest::the_open_simulated_hand_has_its_fingers_8_cm_apart() {
  const robot::SimulatedArm arm(panda(), wb_->scene().current()->planScene());
  const document::ArmGlyph glyph = document::armGlyph(arm.state(), arm.scene());
  QVERIFY(std::fabs(glyph.gripperOpening - 0.08) < 1e-12);
  QVERIFY(!glyph.heldPosition);
  const auto all = document::armSegments(glyph);
  const auto fingers = partsOf(all, ArmSegment::Part::Finger);
  QCOMPARE(fingers.size(), std::size_t(2));
  const double centres = (fingers[0].pose.translation() - fingers[1].pose.translation()).norm();
  QVERIFY(std::fabs(centres - fingers[0].size.y() - 0.08) < 1e-12);
  QVERIFY(partsOf(all, ArmSegment::Part::Held).empty());
}

void ArmViewTest::a_held_object_is_its_extent_at_the_held_position_or_else_a_sphere() {
  auto run = startRun();
  QVERIFY(run);
  QVERIFY(runUntil(*run, [](const robot::ArmState& s) { return !s.heldObject.empty() && s.step == 3 && s.stepProgress >= 0.5; }));
  const robot::ArmState s = run->arm->state();
  QCOMPARE(s.heldObject, std::string("mug"));
  const plan::SceneObject& mug = run->arm->scene().objects[static_cast<std::size_t>(run->arm->scene().find("mug"))];
  QVERIFY(mug.extent.has_value());
  const Eigen::Vector3d size = mug.extent->max - mug.extent->min;
  qInfo("the mug's box: %.3f x %.3f x %.3f m, carried to [%.3f, %.3f, %.3f]", size.x(), size.y(), size.z(),
        s.heldPosition->x(), s.heldPosition->y(), s.heldPosition->z());
  const document::ArmGlyph glyph = document::armGlyph(s, run->arm->scene());
  QVERIFY(glyph.heldExtent && glyph.heldPosition);
  const auto held = partsOf(document::armSegments(glyph), ArmSegment::Part::Held);
  QCOMPARE(held.size(), std::size_t(1));
  QCOMPARE(held[0].shape, ArmSegment::Shape::Box);
  // The perceived box, carried by as much as the marker was.
  const Eigen::Vector3d carried = *s.heldPosition - mug.marker;
  QVERIFY((held[0].pose.translation() - ((mug.extent->min + mug.extent->max) / 2 + carried)).norm() < 1e-9);
  QVERIFY((held[0].size - (mug.extent->max - mug.extent->min)).norm() < 1e-12);
  QVERIFY(carried.z() > 0.01);  // lifted off the table
  // The marker stays in the carried box, and the box between the fingers.
  QVERIFY(mug.extent->shifted(carried).contains(*s.heldPosition, 0.01));
  QVERIFY(mug.extent->shifted(carried).distanceTo(s.tcp.translation()) < 0.05);

  document::ArmGlyph noExtent = glyph;
  noExtent.heldExtent.reset();
  const auto ball = partsOf(document::armSegments(noExtent), ArmSegment::Part::Held);
  QCOMPARE(ball.size(), std::size_t(1));
  QCOMPARE(ball[0].shape, ArmSegment::Shape::Sphere);
  QVERIFY((ball[0].from - *s.heldPosition).norm() < 1e-12);
  noExtent.heldExtent = plan::Box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0.1, 0.1)};  // flat: no box
  QCOMPARE(partsOf(document::armSegments(noExtent), ArmSegment::Part::Held)[0].shape, ArmSegment::Shape::Sphere);
}

void ArmViewTest::bad_frames_give_fewer_shapes_and_never_crash() {
  document::ArmGlyph glyph;
  QVERIFY(document::armSegments(glyph).empty());
  glyph.linkFrames = panda()->linkFrames(panda()->home());
  const std::size_t whole = partsOf(document::armSegments(glyph), ArmSegment::Part::Link).size();
  glyph.linkFrames[3].translation().x() = std::nan("");
  const auto broken = document::armSegments(glyph);
  QCOMPARE(partsOf(broken, ArmSegment::Part::Link).size(), whole - 2);  // both links at frame 3
  for (const auto& s : broken) QVERIFY(s.from.allFinite() && s.to.allFinite() && s.pose.matrix().allFinite());
  glyph.linkFrames.back().linear()(0, 0) = INFINITY;
  QVERIFY(partsOf(document::armSegments(glyph), ArmSegment::Part::Finger).empty());
  glyph.linkFrames.assign(document::kMaxArmFrames + 1, Eigen::Isometry3d::Identity());
  QVERIFY(document::armSegments(glyph).empty());
  glyph.linkFrames.assign(1, Eigen::Isometry3d::Identity());  // only a tcp: the fingers alone
  QCOMPARE(document::armSegments(glyph).size(), std::size_t(3));
  glyph.heldPosition = Eigen::Vector3d(NAN, 0, 0);
  QCOMPARE(document::armSegments(glyph).size(), std::size_t(3));
}

void ArmViewTest::scene_view_with_the_panda_at_home_matches_its_reference() {
  GW_REQUIRE_DISPLAY();
  const robot::SimulatedArm arm(panda(), wb_->scene().current()->planScene());
  auto view = sceneView();
  QVERIFY(view->canRender());
  const QImage without = shot(*view);
  view->setArm(document::armGlyph(arm.state(), arm.scene()));
  const QImage image = shot(*view);
  const test::ImageDifference d = test::compareImages(without, image);
  qInfo("the arm at home changes %.1f%% of the picture", d.changedShare * 100);
  QVERIFY(d.changedShare > 0.01);
  // The camera stands where the sensor stood, behind and above the base: the base and the
  // shoulder are out of the picture, the links from the elbow on are in it.
  const auto frames = arm.state().linkFrames;
  QString onPicture;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (view->widgetPosition(frames[i].translation())) onPicture += QString::fromStdString(panda()->linkNames()[i]) + QLatin1Char(' ');
  qInfo("arm frames on the picture: %s", qPrintable(onPicture));
  const QString why = test::matchReference(image, QStringLiteral("arm_home"));
  QVERIFY2(why.isEmpty(), qPrintable(why));
}

void ArmViewTest::scene_view_mid_pick_holding_the_mug_matches_its_reference() {
  GW_REQUIRE_DISPLAY();
  auto run = startRun();
  QVERIFY(run);
  // Half-way from the lift above the mug to the point above where it goes (the fifth step).
  QVERIFY(runUntil(*run, [](const robot::ArmState& s) { return s.step == 4 && s.stepProgress >= 0.5; }));
  const robot::ArmState s = run->arm->state();
  QCOMPARE(s.heldObject, std::string("mug"));
  QVERIFY(s.heldPosition && s.heldPosition->z() > 0.15);
  auto view = sceneView();
  view->setArm(document::armGlyph(s, run->arm->scene()));
  view->setCurrentStep(static_cast<std::size_t>(s.step));
  QVERIFY(view->currentStep() == std::optional<std::size_t>(4));
  const QImage image = shot(*view);
  QVERIFY(view->widgetPosition(*s.heldPosition).has_value());
  const QString why = test::matchReference(image, QStringLiteral("arm_mid_pick"));
  QVERIFY2(why.isEmpty(), qPrintable(why));
  // The comparison tells the arms apart: mid-pick is outside the home reference's tolerance.
  const QImage home(QStringLiteral(GW_SOURCE_DIR "/tests/widgets/references/arm_home.png"));
  if (!home.isNull()) {
    const test::ImageDifference d = test::compareImages(image, home);
    qInfo("mid-pick against the home reference: mean %.2f, changed %.2f%%", d.meanAbs, d.changedShare * 100);
    QVERIFY(d.meanAbs > 6.0 || d.changedShare > 0.03);
  }
  // From the side the whole arm shows: its base on the axes, the mug between the fingers above
  // the table, the ring on the step's waypoint.
  view->orbit(90, 20);
  const QString sideWhy = test::matchReference(shot(*view), QStringLiteral("arm_mid_pick_side"));
  QVERIFY2(sideWhy.isEmpty(), qPrintable(sideWhy));
}

void ArmViewTest::following_the_arm_30_times_keeps_the_cloud_and_the_camera() {
  GW_REQUIRE_DISPLAY();
  auto run = startRun();
  QVERIFY(run);
  auto view = sceneView();
  view->orbit(20, 10);  // an operator's own view, which following the arm must keep
  view->setArm(document::armGlyph(run->arm->state(), run->arm->scene()));
  const QImage first = shot(*view);
  const ui::OffscreenScene* scene = view->offscreen();
  QVERIFY(scene);
  const ui::SceneCounts before = scene->counts();
  const ui::CameraPose camera = scene->camera();
  QVERIFY(before.armParts > 10);
  int grasped = 0, mostParts = 0;
  for (int i = 0; i < 30; ++i) {
    for (int k = 0; k < 10; ++k) QVERIFY2(run->advance(), run->failure.c_str());  // a third of a second
    const robot::ArmState s = run->arm->state();
    grasped += s.heldObject.empty() ? 0 : 1;
    const int renders = view->renders();
    view->setArm(document::armGlyph(s, run->arm->scene()));
    view->grab();
    view->grab();  // nothing changed in between: no second render
    QCOMPARE(view->renders(), renders + 1);
    mostParts = std::max(mostParts, scene->counts().armParts);
  }
  const ui::SceneCounts after = scene->counts();
  QCOMPARE(after.cloudBuilds, before.cloudBuilds);
  QCOMPARE(after.props, before.props);
  const ui::CameraPose now = scene->camera();
  QVERIFY((now.position - camera.position).norm() < 1e-12);
  QVERIFY((now.focalPoint - camera.focalPoint).norm() < 1e-12);
  QVERIFY((now.viewUp - camera.viewUp).norm() < 1e-12);
  QVERIFY(grasped > 0);                       // the run got as far as holding the mug ...
  QCOMPARE(mostParts, before.armParts + 1);  // ... which added its box to the arm's group
  const QImage last = view->grab().toImage();
  QVERIFY(test::compareImages(first, last).meanAbs > 0.5);  // and the arm moved on the picture
  view->setArm(std::nullopt);
  QCOMPARE(scene->counts().props, before.props - 1);
}

void ArmViewTest::the_current_step_rings_its_waypoint_and_survives_new_geometry() {
  GW_REQUIRE_DISPLAY();
  auto view = sceneView();
  const QImage plain = shot(*view);
  const ui::SceneCounts base = view->offscreen()->counts();
  const document::Waypoint& w = geometry_.path.back();
  view->setCurrentStep(w.row);
  const QImage ringed = view->grab().toImage();
  QCOMPARE(view->offscreen()->counts().props, base.props + 2);  // the glow and its ring
  const auto at = view->widgetPosition(w.position);
  QVERIFY(at.has_value());
  // The ring shows around the waypoint and nowhere far from it.
  const QRect near(at->toPoint() - QPoint(40, 40), QSize(80, 80));
  const test::ImageDifference close = test::compareImages(plain.copy(near), ringed.copy(near));
  const test::ImageDifference whole = test::compareImages(plain, ringed);
  qInfo("the ring changes %.1f%% near its waypoint, %.2f%% of the picture", close.changedShare * 100,
        whole.changedShare * 100);
  QVERIFY(close.changedShare > 0.05);
  QVERIFY(whole.changedShare * plain.width() * plain.height() < 2 * close.changedShare * near.width() * near.height());
  // A grasp row rings the move it grasps at; a new geometry keeps the ring and the arm.
  view->setCurrentStep(std::size_t(2));
  QCOMPARE(view->offscreen()->counts().props, base.props + 2);
  const plan::Scene& planScene = wb_->scene().current()->planScene();
  view->setArm(document::armGlyph(robot::SimulatedArm(panda(), planScene).state(), planScene));
  view->setGeometry3D(geometry_, wb_->scene().current()->frame().cameraToBase, false);
  QCOMPARE(view->offscreen()->counts().props, base.props + 3);
  view->setCurrentStep(std::nullopt);
  QCOMPARE(view->offscreen()->counts().props, base.props + 1);
  QVERIFY(test::compareImages(plain, view->grab().toImage()).changedShare > 0.01);  // the arm
}

// A live stream delivers scenes faster than the view draws: only the newest is built, once, when
// a picture needs it.
void ArmViewTest::a_burst_of_scenes_builds_the_cloud_once_for_the_picture_that_shows_the_last() {
  GW_REQUIRE_DISPLAY();
  auto view = sceneView();
  const QImage reference = shot(*view);
  const ui::SceneCounts before = view->offscreen()->counts();
  document::SceneGeometry other = geometry_;
  other.cloud.base.resize(other.cloud.base.size() / 3);
  other.cloud.rgb.resize(other.cloud.base.size());
  other.cloud.confidence.resize(other.cloud.base.size());
  other.markers.clear();
  const Eigen::Isometry3d pose = wb_->scene().current()->frame().cameraToBase;
  const int renders = view->renders();
  for (int i = 0; i < 9; ++i) view->setGeometry3D(other, pose, i == 0);
  view->setGeometry3D(geometry_, pose, false);
  QCOMPARE(view->renders(), renders);  // nothing drawn yet
  const QImage shown = view->grab().toImage();
  QCOMPARE(view->renders(), renders + 1);
  QCOMPARE(view->offscreen()->counts().cloudBuilds, before.cloudBuilds + 1);
  // The picture is the last scene's, with the camera reset the first one asked for.
  const test::ImageDifference d = test::compareImages(reference, shown);
  QVERIFY2(d.meanAbs < 0.5, qPrintable(QStringLiteral("mean abs difference %1").arg(d.meanAbs)));
  // The scenes reach the VTK scene in order: the arm set after a pending scene is kept by it.
  view->setGeometry3D(other, pose, false);
  view->setArm(document::armGlyph(robot::SimulatedArm(panda(), wb_->scene().current()->planScene()).state(),
                                  wb_->scene().current()->planScene()));
  QCOMPARE(view->offscreen()->counts().cloudBuilds, before.cloudBuilds + 2);
  QVERIFY(view->offscreen()->counts().armParts > 10);
}

int testMain(int argc, char** argv) {
  if (!qEnvironmentVariableIsSet("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  ArmViewTest test;
  return QTest::qExec(&test, argc, argv);
}

GW_TEST_CUSTOM_MAIN(testMain)

}  // namespace arm_view_gui_test

#include "arm_view_gui_test.moc"
