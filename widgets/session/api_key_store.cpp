#include "session/api_key_store.h"

#include <qt6keychain/keychain.h>

#include <QDir>
#include <QEventLoop>
#include <QFile>
#include <QFileInfo>
#include <QPointer>
#include <QTimer>

#include <memory>

namespace gw::ui {
namespace {

constexpr const char* kKeyring = "the desktop keyring";
constexpr qint64 kMaxKeyBytes = 4096;

struct Answer {
  bool finished = false;
  QKeychain::Error error = QKeychain::OtherError;
  QString message, text;
};

// Runs one keyring job to its end (or timeoutMs). The job deletes itself when it finishes, also
// after a timeout, so nothing here outlives this call but the shared answer.
template <typename Job>
Answer runJob(Job* job, int timeoutMs) {
  auto answer = std::make_shared<Answer>();
  QEventLoop loop;
  QPointer<QEventLoop> alive(&loop);
  job->setAutoDelete(true);
  QObject::connect(job, &QKeychain::Job::finished, [answer, alive](QKeychain::Job* j) {
    answer->finished = true;
    answer->error = j->error();
    answer->message = j->errorString();
    if (auto* read = qobject_cast<QKeychain::ReadPasswordJob*>(j)) answer->text = read->textData();
    if (alive) alive->quit();
  });
  QTimer::singleShot(timeoutMs, &loop, &QEventLoop::quit);
  job->start();
  if (!answer->finished) loop.exec();
  if (!answer->finished) {
    Answer late;
    late.message = QStringLiteral("no answer in %1 ms").arg(timeoutMs);
    return late;
  }
  return *answer;
}

std::string why(const Answer& a) { return a.message.toStdString(); }

}  // namespace

ApiKeyStore::ApiKeyStore(QString service, QString fallbackFolder, int timeoutMs)
    : service_(std::move(service)), folder_(std::move(fallbackFolder)), timeoutMs_(timeoutMs) {}

QString ApiKeyStore::fallbackFile(const std::string& account) const {
  return QDir(folder_).filePath(QString::fromStdString("api_key_" + account));
}

Status ApiKeyStore::save(const std::string& account, const std::string& key) {
  auto* job = new QKeychain::WritePasswordJob(service_);
  job->setKey(QString::fromStdString(account));
  job->setTextData(QString::fromStdString(key));
  const Answer a = runJob(job, timeoutMs_);
  const QString path = fallbackFile(account);
  if (a.error == QKeychain::NoError) {
    QFile::remove(path);  // one copy only, in the keyring
    lastLocation_ = kKeyring;
    return {};
  }
  // No keyring: a file only the user can read, in a folder only the user can enter. The file
  // gets its permissions while still empty, before the key is written into it.
  if (!QDir().mkpath(folder_))
    return makeError("cannot create " + folder_.toStdString() + " for the API key (no keyring: " + why(a) + ")");
  QFile::setPermissions(folder_, QFile::ReadOwner | QFile::WriteOwner | QFile::ExeOwner);
  QFile file(path);
  if (!file.open(QIODevice::WriteOnly | QIODevice::Truncate) ||
      !file.setPermissions(QFile::ReadOwner | QFile::WriteOwner) ||
      file.write(QByteArray::fromStdString(key)) != qint64(key.size()) || !file.flush())
    return makeError("cannot write the API key to " + path.toStdString() + ": " +
                     file.errorString().toStdString() + " (no keyring: " + why(a) + ")");
  lastLocation_ = path;
  return {};
}

Result<std::optional<std::string>> ApiKeyStore::load(const std::string& account) {
  auto* job = new QKeychain::ReadPasswordJob(service_);
  job->setKey(QString::fromStdString(account));
  const Answer a = runJob(job, timeoutMs_);
  if (a.error == QKeychain::NoError) {
    lastLocation_ = kKeyring;
    return std::optional<std::string>(a.text.toStdString());
  }
  const QString path = fallbackFile(account);
  QFile file(path);
  if (!file.exists()) {
    lastLocation_.clear();
    return std::optional<std::string>();  // not in the keyring (or none there), no file: none kept
  }
  // A key file others could read is made private again before it is used.
  const auto open = QFile::ReadGroup | QFile::WriteGroup | QFile::ReadOther | QFile::WriteOther;
  if (file.permissions() & open) file.setPermissions(QFile::ReadOwner | QFile::WriteOwner);
  if (file.size() > kMaxKeyBytes)
    return makeError(path.toStdString() + ": larger than an API key (" + std::to_string(file.size()) + " bytes)");
  if (!file.open(QIODevice::ReadOnly))
    return makeError("cannot read the API key from " + path.toStdString() + ": " + file.errorString().toStdString());
  lastLocation_ = path;
  return std::optional<std::string>(file.readAll().trimmed().toStdString());
}

Status ApiKeyStore::forget(const std::string& account) {
  auto* job = new QKeychain::DeletePasswordJob(service_);
  job->setKey(QString::fromStdString(account));
  const Answer a = runJob(job, timeoutMs_);
  const QString path = fallbackFile(account);
  if (QFile::exists(path) && !QFile::remove(path))
    return makeError("cannot remove the API key file " + path.toStdString());
  // A keyring that is there but refuses to delete keeps the key: say so.
  if (a.error == QKeychain::CouldNotDeleteEntry)
    return makeError("the desktop keyring did not delete the API key: " + why(a));
  return {};
}

}  // namespace gw::ui
