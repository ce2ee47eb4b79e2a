// Shared by the workbench's GUI tests: where the sample scene is, a workbench set up for a test
// folder, and screenshot comparison against tests/widgets/references/ with a tolerance
// (GW_UPDATE_REFERENCES=1 writes the references instead).
#pragma once

#include "session/workbench.h"
#include "support/under_ci.h"

#include <QImage>
#include <QString>

#include <memory>

namespace gw::test {

QString sampleScene();         // resources/samples/mug_scene.json (the mug PCD from shared data)
QString dataFile(const char* relative);  // GW_DATA_DIR/relative
QString scratch(const QString& name);    // GW_TEST_TMP/name, its folder created

// Offline planner, outbox and archive in the test's scratch folder.
ui::WorkbenchSettings testSettings();

// Opens `paths` and waits for perception; null (with a QtTest failure message) when it failed.
bool openAndWait(ui::Workbench& wb, const QStringList& paths, int timeoutMs = 120000);

struct ImageDifference {
  double meanAbs = 0;        // per channel, 0..255
  double changedShare = 0;   // pixels with a channel off by more than 48
  bool sizeMatches = true;
};
ImageDifference compareImages(const QImage& a, const QImage& b);

// Compares `shot` with references/<name>.png; on GW_UPDATE_REFERENCES=1 (or a missing
// reference under that variable) writes it. Also writes the shot to the scratch folder for
// inspection. Returns an empty string when it matches, else why not.
QString matchReference(const QImage& shot, const QString& name, double maxMeanAbs = 6.0,
                       double maxChangedShare = 0.03);

bool displayAvailable();

}  // namespace gw::test

// Skips a test that needs an X display when none is there; under CI a missing Xvfb fails the run
// instead of turning the 3D views' tests into silent skips (support/under_ci.h).
#define GW_REQUIRE_DISPLAY()                                                                      \
  do {                                                                                            \
    if (!gw::test::displayAvailable())                                                            \
      GW_SKIP_OR_FAIL_UNDER_CI("no X display: VTK needs one (run under xvfb-run; scripts/test.sh does)"); \
  } while (false)

