// QString from the UTF-8 std::string every stage passes around, for the stages and widgets that
// link Qt Core (core itself does not: this header is all there is).
#pragma once

#include <QString>

#include <string>

namespace gw {

inline QString qs(const std::string& s) { return QString::fromStdString(s); }

}  // namespace gw
