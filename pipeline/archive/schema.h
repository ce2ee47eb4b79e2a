// The archive's schema as an ordered list of migrations; PRAGMA user_version records how many
// have run. A database is always migrated one version at a time, each step in one transaction.
#pragma once

#include "archive/sqlite.h"

namespace gw::archive {

// Brings `db` to `version` (at most the newest); refuses databases newer than this build knows.
Status migrateTo(Database& db, int version);
Result<int> userVersion(Database& db);

}  // namespace gw::archive
