#include "common/action_units.h"

#include "core/numbers.h"

#include <QStringList>

#include <cmath>

namespace gw::ui {
namespace {

QString num(double v) { return QString::fromStdString(formatGeneral(v, 4)); }
QString fixed(double v) { return QString::fromStdString(formatFixed(v, 2)); }
QString quoted(const std::string& name) { return QStringLiteral("'%1'").arg(QString::fromStdString(name)); }

}  // namespace

QString parametersWithUnits(const plan::Action& a) {
  QStringList parts;
  switch (a.kind) {
    case plan::ActionKind::MoveTo:
      if (a.position)
        parts << QStringLiteral("[%1, %2, %3] m").arg(fixed(a.position->x()), fixed(a.position->y()), fixed(a.position->z()));
      else if (!a.object.empty())
        parts << quoted(a.object);
      break;
    case plan::ActionKind::Grasp:
      if (!a.object.empty()) parts << quoted(a.object);
      if (a.forceN) parts << QStringLiteral("%1 N").arg(num(*a.forceN));
      break;
    case plan::ActionKind::Release:
      if (!a.object.empty()) parts << quoted(a.object);
      break;
    case plan::ActionKind::Rotate:
      if (a.rotation && a.rotation->axisAngle && a.rotation->axis.cwiseAbs().maxCoeff() > 0.999999 &&
          std::abs(a.rotation->axis.norm() - 1) < 1e-6) {
        int k = 0;
        a.rotation->axis.cwiseAbs().maxCoeff(&k);
        const bool negative = a.rotation->axis[k] < 0;
        parts << QStringLiteral("about %1%2, %3\u00b0")
                     .arg(negative ? QStringLiteral("-") : QString(), QString(QChar("xyz"[k])), num(a.rotation->angleDeg));
      } else if (a.rotation && a.rotation->axisAngle)
        parts << QStringLiteral("axis [%1, %2, %3], %4\u00b0")
                     .arg(num(a.rotation->axis.x()), num(a.rotation->axis.y()), num(a.rotation->axis.z()),
                          num(a.rotation->angleDeg));
      else if (a.rotation)
        parts << QStringLiteral("roll %1\u00b0, pitch %2\u00b0, yaw %3\u00b0")
                     .arg(num(a.rotation->rollDeg), num(a.rotation->pitchDeg), num(a.rotation->yawDeg));
      break;
  }
  if (a.speed) parts << QStringLiteral("speed %1 m/s").arg(num(*a.speed));
  if (!a.approach.empty()) parts << QStringLiteral("approach %1").arg(QString::fromStdString(a.approach));
  else if (a.approachDistance) parts << QStringLiteral("approach %1 m").arg(num(*a.approachDistance));
  return parts.join(QStringLiteral(", "));
}

}  // namespace gw::ui
