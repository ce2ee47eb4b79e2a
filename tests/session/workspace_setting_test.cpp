// The workspace setting: kept in the settings file and read back, checked (a malformed box names
// the setting and keeps the defaults), and taken from the settings JSON.
#include "session/workbench_settings.h"
#include "support/test_main.h"

#include <QSettings>
#include <QTemporaryDir>
#include <QtTest>

namespace workspace_setting_test {

using namespace gw;

class WorkspaceSettingTest : public QObject {
  Q_OBJECT

 private slots:
  void the_workspace_round_trips_through_the_settings_file() {
    QTemporaryDir dir;
    QVERIFY(dir.isValid());
    const QString ini = dir.filePath("settings.ini");
    ui::WorkbenchSettings s = ui::defaultSettings();
    QVERIFY(s.workspace.empty());  // the default: the arm's reach above the support
    s.workspace = "-0.5,-0.6,0,0.5,0.6,1.2";
    QVERIFY(s.validate().ok());
    {
      QSettings store(ini, QSettings::IniFormat);
      QVERIFY(ui::saveSettings(store, s).ok());
    }
    QSettings store(ini, QSettings::IniFormat);
    const ui::WorkbenchSettings back = ui::loadSettings(store, ui::defaultSettings());
    QCOMPARE(back.workspace, s.workspace);
  }

  void a_malformed_workspace_is_refused() {
    ui::WorkbenchSettings s = ui::defaultSettings();
    s.workspace = "0,0,0,1,1";
    const Status st = s.validate();
    QVERIFY(!st.ok());
    QVERIFY2(st.error().find("workspace") != std::string::npos, st.error().c_str());
    s.workspace = "1,0,0,0,1,1";
    QVERIFY(!s.validate().ok());
  }

  void the_settings_json_sets_it() {
    auto s = ui::settingsFromJson(nlohmann::json{{"workspace", "0,-1,0,1,1,1"}}, ui::defaultSettings());
    QVERIFY2(s.ok(), s.error().c_str());
    QCOMPARE(s->workspace, std::string("0,-1,0,1,1,1"));
  }
};

GW_TEST_APPLESS_MAIN(WorkspaceSettingTest)

}  // namespace workspace_setting_test

#include "workspace_setting_test.moc"
