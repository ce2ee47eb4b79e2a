// The outbox: a copy of every plan the workbench hands to the arm, with its approval, the
// verification it passed and where it came from, one JSON file per send (plan-<UTC time>.json)
// in a folder the operator chooses (default: the application data folder's outbox/).
#pragma once

#include "core/result.h"

#include <nlohmann/json.hpp>

#include <string>

namespace gw::document {

class Outbox {
 public:
  explicit Outbox(std::string folder) : folder_(std::move(folder)) {}
  const std::string& folder() const { return folder_; }

  // Writes `record` as folder/plan-<yyyyMMdd-HHmmss-zzz>.json (a second record in the same
  // millisecond gets -2, -3, ...) and returns the path; the folder is created when missing.
  Result<std::string> record(const nlohmann::json& record) const;

 private:
  std::string folder_;
};

}  // namespace gw::document
