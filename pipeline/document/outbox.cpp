#include "document/outbox.h"

#include "core/files.h"

#include <QDateTime>

#include <filesystem>

namespace gw::document {

Result<std::string> Outbox::record(const nlohmann::json& record) const {
  if (folder_.empty()) return makeError("the outbox folder is not set");
  if (auto st = ensureDirectory(folder_); !st) return Error{st.error()};
  const std::string stamp =
      QDateTime::currentDateTimeUtc().toString(QStringLiteral("yyyyMMdd-HHmmss-zzz")).toStdString();
  std::string path = folder_ + "/plan-" + stamp + ".json";
  for (int n = 2; std::filesystem::exists(path); ++n) path = folder_ + "/plan-" + stamp + "-" + std::to_string(n) + ".json";
  const std::string text = record.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  if (auto st = writeFile(path, text); !st) return Error{st.error()};
  return path;
}

}  // namespace gw::document
