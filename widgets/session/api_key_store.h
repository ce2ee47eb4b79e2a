// Where a remembered API key lives: the desktop keyring through QtKeychain (the Secret Service of
// GNOME Keyring or KWallet on Linux, the Keychain on macOS, the Credential Store on Windows) when
// one answers, else a file only the user can read (mode 0600) in a folder beside the settings
// file. Never the settings file itself. The calls block until the keyring answers (a few
// milliseconds; at most timeoutMs, after which the file is used).
#pragma once

#include "core/result.h"

#include <QString>

#include <optional>
#include <string>

namespace gw::ui {

class ApiKeyStore {
 public:
  // service: the keyring's service name (one per application); fallbackFolder: where the
  // user-only files go when there is no keyring.
  ApiKeyStore(QString service, QString fallbackFolder, int timeoutMs = 5000);

  // account names one key ("vlm", "slm"). Saving replaces what was there, in both places.
  Status save(const std::string& account, const std::string& key);
  // The key, or nullopt when none is kept; an error when the keyring or the file cannot be read.
  Result<std::optional<std::string>> load(const std::string& account);
  // Removes the key from the keyring and the file (nothing kept is not an error).
  Status forget(const std::string& account);

  // Where the last save or load found its answer: "the desktop keyring" or the file's path.
  const QString& lastLocation() const { return lastLocation_; }
  QString fallbackFile(const std::string& account) const;

 private:
  QString service_, folder_, lastLocation_;
  int timeoutMs_;
};

}  // namespace gw::ui
