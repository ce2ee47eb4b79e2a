// The no-2D row's redaction: coordinates in the feedback become the names of the objects they lie
// at, lone numbers that spell a hidden coordinate are withheld, and a turn loses its ROI.
#include "loop/redact.h"
#include "support/test_main.h"

#include <QtTest/QtTest>

namespace redact_test {

using namespace gw;

class RedactTest : public QObject {
  Q_OBJECT

  std::vector<loop::HiddenPoint> hidden() const {
    return {{"headphone", {0.39, 0.45, 0.22}}, {"stand", {0.512, 0.131, 0.327}}};
  }

 private slots:
  void a_vector_near_an_object_becomes_its_name() {
    const std::string out = loop::redactCoordinates("Fix: move_to [0.39, 0.45, 0.22] before the grasp", hidden());
    QCOMPARE(out, std::string("Fix: move_to the headphone's position before the grasp"));
    QCOMPARE(loop::redactCoordinates("release over (51.2, 13.1, 33) cm", hidden()),
             std::string("release over the stand's position"));
    QCOMPARE(loop::redactCoordinates("go to [0.9, -0.5, 0.7]", hidden()), std::string("go to a position"));
    QCOMPARE(loop::redactCoordinates("the pixel [320, 240]", hidden()), std::string("the pixel a position"));
  }

  void a_lone_number_that_spells_a_hidden_coordinate_is_withheld() {
    const std::string out = loop::redactCoordinates("raise z to 0.327 and keep x at 0.512; use 4 N; 0.8 m/s", hidden());
    QVERIFY2(out.find("0.327") == std::string::npos && out.find("0.512") == std::string::npos, out.c_str());
    QVERIFY2(out.find("4 N") != std::string::npos && out.find("0.8 m/s") != std::string::npos, out.c_str());
  }

  void text_without_coordinates_is_unchanged() {
    const std::string text = "step 3: use at most 5 N on the mug; grasp only after moving to it";
    QCOMPARE(loop::redactCoordinates(text, hidden()), text);
    QCOMPARE(loop::redactCoordinates("[0.39, 0.45, 0.22]", {}), std::string("[0.39, 0.45, 0.22]"));
  }

  void a_turn_loses_coordinates_everywhere_and_its_roi() {
    loop::VlmTurn t;
    t.feedback = "Change one thing: step 4: move_to [0.390, 0.450, 0.220].";
    t.history.push_back({1, "{\"task_steps\": []}", "release at [0.51, 0.13, 0.33]", 0.5});
    t.knownCorrections.push_back("hang it at [0.512, 0.131, 0.337]");
    loop::RoiPoint roi;
    t.roi = roi;
    loop::redactTurn(t, hidden());
    QVERIFY2(t.feedback.find("0.39") == std::string::npos, t.feedback.c_str());
    QVERIFY(t.feedback.find("headphone") != std::string::npos);
    QVERIFY2(t.history[0].feedback.find("stand") != std::string::npos, t.history[0].feedback.c_str());
    QVERIFY(t.knownCorrections[0].find("0.512") == std::string::npos);
    QVERIFY(!t.roi);
  }

  void the_scene_gives_markers_candidates_and_extent_corners() {
    plan::Scene scene;
    plan::SceneObject o;
    o.name = "mug";
    o.marker = {0.4, 0.1, 0.05};
    o.extent = plan::Box{{0.36, 0.06, 0.0}, {0.44, 0.14, 0.1}};
    o.candidates.push_back({{100, 100}, {0.41, 0.1, 0.05}, 0.9});
    scene.objects.push_back(o);
    const auto points = loop::hiddenPoints(scene);
    QCOMPARE(points.size(), std::size_t(10));
    for (const auto& p : points) QCOMPARE(p.name, std::string("mug"));
  }
};

GW_TEST_APPLESS_MAIN(RedactTest)

}  // namespace redact_test

#include "redact_test.moc"
