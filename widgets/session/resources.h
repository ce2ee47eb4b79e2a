// The compiled-in resources of the workbench (icons, default settings), compiled into gw_session:
// a static library's resources need an explicit first registration before anything reads
// ":/groundwork/...". The panels' icons are read through common/resources.h.
#pragma once

namespace gw::ui {

void initResources();  // idempotent

}  // namespace gw::ui
