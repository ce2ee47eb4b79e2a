// A remembered API key goes to the desktop keyring when one answers, else to a file only the user
// can read, and never into the settings file. The keyring is a real one: GNOME Keyring's Secret
// Service on a private D-Bus session bus started here (a bus config without service activation, so
// stopping the daemon really leaves no keyring), and the keys are read back by secret-tool, a
// client of its own (libsecret), not by the code under test.
#include "session/api_key_store.h"
#include "session/workbench_settings.h"
#include "support/scratch.h"
#include "support/test_main.h"

#include <QDir>
#include <QFile>
#include <QProcess>
#include <QSettings>
#include <QTemporaryDir>
#include <QtTest>

#include <memory>

namespace api_key_store_test {

using namespace gw;

namespace {

const QString kService = QStringLiteral("GroundworkTest");
const char* kKey = "sk-test-remembered-0123456789";

// A session bus with no service activation: when the keyring daemon stops, no keyring is there.
const char* kBusConfig =
    "<!DOCTYPE busconfig PUBLIC \"-//freedesktop//DTD D-Bus Bus Configuration 1.0//EN\"\n"
    " \"http://www.freedesktop.org/standards/dbus/1.0/busconfig.dtd\">\n"
    "<busconfig>\n"
    "  <type>session</type>\n"
    "  <listen>unix:tmpdir=/tmp</listen>\n"
    "  <auth>EXTERNAL</auth>\n"
    "  <policy context=\"default\">\n"
    "    <allow send_destination=\"*\" eavesdrop=\"true\"/>\n"
    "    <allow eavesdrop=\"true\"/>\n"
    "    <allow own=\"*\"/>\n"
    "  </policy>\n"
    "</busconfig>\n";

QString scratch(const QString& name) {
  const QString dir = QString::fromStdString(test::scratchRoot());
  QDir().mkpath(dir);
  return dir + QLatin1Char('/') + name;
}

bool fileHolds(const QString& path, const QByteArray& text) {
  QFile f(path);
  return f.open(QIODevice::ReadOnly) && f.readAll().contains(text);
}

ui::WorkbenchSettings rememberedKey(bool remember) {
  ui::WorkbenchSettings s = ui::defaultSettings();
  s.vlm.kind = "openai";
  s.vlm.apiKey = s.slm.apiKey = kKey;
  s.rememberApiKey = remember;
  return s;
}

}  // namespace

class ApiKeyStoreTest : public QObject {
  Q_OBJECT

  QTemporaryDir runtime_{QStringLiteral("/tmp/gw-keyring-XXXXXX")};
  QProcess bus_, keyring_;
  QProcessEnvironment env_ = QProcessEnvironment::systemEnvironment();

  // What an independent client of the keyring finds for `account`: the secret, or "" for none.
  QString keyringLookup(const QString& account) {
    QProcess p;
    p.setProcessEnvironment(env_);
    p.start(QStringLiteral("secret-tool"),
            {QStringLiteral("lookup"), QStringLiteral("server"), kService, QStringLiteral("user"), account});
    p.waitForFinished(10000);
    return QString::fromUtf8(p.readAllStandardOutput());
  }

  // The Secret Service answers once its name is on the bus.
  bool secretServiceOnBus() {
    QProcess p;
    p.setProcessEnvironment(env_);
    p.start(QStringLiteral("dbus-send"),
            {QStringLiteral("--session"), QStringLiteral("--print-reply"), QStringLiteral("--dest=org.freedesktop.DBus"),
             QStringLiteral("/org/freedesktop/DBus"), QStringLiteral("org.freedesktop.DBus.NameHasOwner"),
             QStringLiteral("string:org.freedesktop.secrets")});
    p.waitForFinished(5000);
    return p.readAllStandardOutput().contains("boolean true");
  }

  ui::ApiKeyStore store() { return ui::ApiKeyStore(kService, scratch(QStringLiteral("keys")), 3000); }

 private slots:
  void initTestCase() {
    QVERIFY(runtime_.isValid());
    const QString config = runtime_.filePath(QStringLiteral("bus.conf"));
    QFile conf(config);
    QVERIFY(conf.open(QIODevice::WriteOnly));
    conf.write(kBusConfig);
    conf.close();
    bus_.start(QStringLiteral("dbus-daemon"),
               {QStringLiteral("--config-file=") + config, QStringLiteral("--nofork"), QStringLiteral("--print-address=1")});
    QVERIFY2(bus_.waitForStarted(10000), "dbus-daemon (Debian's dbus-daemon) is needed: scripts/install-deps.sh");
    QVERIFY(bus_.waitForReadyRead(10000));
    const QByteArray address = bus_.readLine().trimmed();
    QVERIFY(address.startsWith("unix:"));
    // This process and every child talk to the private bus; the keyring keeps its files here.
    qputenv("DBUS_SESSION_BUS_ADDRESS", address);
    env_.insert(QStringLiteral("DBUS_SESSION_BUS_ADDRESS"), QString::fromLatin1(address));
    env_.insert(QStringLiteral("XDG_RUNTIME_DIR"), runtime_.path());
    env_.insert(QStringLiteral("XDG_DATA_HOME"), runtime_.filePath(QStringLiteral("data")));
    keyring_.setProcessEnvironment(env_);
    keyring_.start(QStringLiteral("gnome-keyring-daemon"),
                   {QStringLiteral("--foreground"), QStringLiteral("--unlock"), QStringLiteral("--components=secrets")});
    QVERIFY2(keyring_.waitForStarted(10000), "gnome-keyring-daemon is needed: scripts/install-deps.sh");
    keyring_.write("test-password");
    keyring_.closeWriteChannel();
    QTRY_VERIFY_WITH_TIMEOUT(secretServiceOnBus(), 15000);
  }

  void cleanupTestCase() {
    keyring_.kill();
    keyring_.waitForFinished(5000);
    bus_.kill();
    bus_.waitForFinished(5000);
  }

  void a_remembered_key_goes_to_the_keyring_and_nowhere_else() {
    const QString ini = scratch(QStringLiteral("keyring.ini"));
    QFile::remove(ini);
    ui::ApiKeyStore keys = store();
    {
      QSettings settings(ini, QSettings::IniFormat);
      const Status st = ui::saveSettings(settings, rememberedKey(true), &keys);
      QVERIFY2(st.ok(), st.ok() ? "" : st.error().c_str());
    }
    QCOMPARE(keys.lastLocation(), QStringLiteral("the desktop keyring"));
    QCOMPARE(keyringLookup(QStringLiteral("vlm")), QString::fromLatin1(kKey));
    QVERIFY(!fileHolds(ini, kKey));
    QVERIFY(!QFile::exists(keys.fallbackFile("vlm")));
    QSettings settings(ini, QSettings::IniFormat);
    const ui::WorkbenchSettings back = ui::loadSettings(settings, ui::defaultSettings(), &keys);
    QCOMPARE(back.vlm.apiKey, std::string(kKey));
    QVERIFY(back.rememberApiKey);
  }

  void a_key_no_longer_remembered_leaves_the_keyring() {
    const QString ini = scratch(QStringLiteral("forget.ini"));
    ui::ApiKeyStore keys = store();
    QSettings settings(ini, QSettings::IniFormat);
    QVERIFY(ui::saveSettings(settings, rememberedKey(true), &keys).ok());
    QCOMPARE(keyringLookup(QStringLiteral("vlm")), QString::fromLatin1(kKey));
    QVERIFY(ui::saveSettings(settings, rememberedKey(false), &keys).ok());
    QCOMPARE(keyringLookup(QStringLiteral("vlm")), QString());
    QVERIFY(ui::loadSettings(settings, ui::defaultSettings(), &keys).vlm.apiKey.empty());
  }

  void a_key_an_older_version_wrote_into_the_settings_file_moves_to_the_keyring() {
    const QString ini = scratch(QStringLiteral("legacy.ini"));
    QFile::remove(ini);
    {
      QSettings settings(ini, QSettings::IniFormat);
      settings.setValue("remember_api_key", true);
      settings.setValue("vlm/kind", "openai");
      settings.setValue("vlm/api_key", kKey);
    }
    ui::ApiKeyStore keys = store();
    {
      QSettings settings(ini, QSettings::IniFormat);
      QCOMPARE(ui::loadSettings(settings, ui::defaultSettings(), &keys).vlm.apiKey, std::string(kKey));
    }
    QVERIFY(!fileHolds(ini, kKey));
    QCOMPARE(keyringLookup(QStringLiteral("vlm")), QString::fromLatin1(kKey));
  }

  // Last: this one stops the keyring.
  void without_a_keyring_the_key_goes_to_a_file_only_the_user_can_read() {
    keyring_.kill();
    QVERIFY(keyring_.waitForFinished(5000));
    const QString ini = scratch(QStringLiteral("file.ini"));
    QFile::remove(ini);
    ui::ApiKeyStore keys = store();
    QFile::remove(keys.fallbackFile("vlm"));
    {
      QSettings settings(ini, QSettings::IniFormat);
      const Status st = ui::saveSettings(settings, rememberedKey(true), &keys);
      QVERIFY2(st.ok(), st.ok() ? "" : st.error().c_str());
    }
    const QString file = keys.fallbackFile("vlm");
    QCOMPARE(keys.lastLocation(), keys.fallbackFile("slm"));  // saved last, beside the vlm key
    QVERIFY(!fileHolds(ini, kKey));
    QVERIFY(fileHolds(file, kKey));
    QCOMPARE(QFile::permissions(file), QFile::ReadOwner | QFile::WriteOwner | QFile::ReadUser | QFile::WriteUser);
    QCOMPARE(QFile::permissions(QFileInfo(file).absolutePath()) & (QFile::ReadOther | QFile::ReadGroup),
             QFile::Permissions());
    {
      QSettings settings(ini, QSettings::IniFormat);
      QCOMPARE(ui::loadSettings(settings, ui::defaultSettings(), &keys).vlm.apiKey, std::string(kKey));
    }
    // A key file someone made readable to others is made private again before it is used.
    QFile::setPermissions(file, QFile::ReadOwner | QFile::WriteOwner | QFile::ReadOther);
    QCOMPARE(keys.load("vlm").value().value_or(""), std::string(kKey));
    QCOMPARE(QFile::permissions(file) & QFile::ReadOther, QFile::Permissions());
    QVERIFY(keys.forget("vlm").ok());
    QVERIFY(!QFile::exists(file));
    QVERIFY(!keys.load("vlm").value().has_value());
  }
};

GW_TEST_GUILESS_MAIN(ApiKeyStoreTest)

}  // namespace api_key_store_test

#include "api_key_store_test.moc"
