#include "session/file_dialogs.h"

#include <QDir>
#include <QFileInfo>
#include <QSettings>

namespace gw::ui {

QString dialogFolder(const QString& kind) {
  const QString folder = QSettings().value(QStringLiteral("dialogs/") + kind).toString();
  return !folder.isEmpty() && QFileInfo(folder).isDir() ? folder : QDir::homePath();
}

void rememberDialogFolder(const QString& kind, const QString& chosen) {
  if (chosen.isEmpty()) return;
  const QFileInfo info(chosen);
  QSettings().setValue(QStringLiteral("dialogs/") + kind, info.isDir() ? info.absoluteFilePath() : info.absolutePath());
}

QString inputFileFilter() {
  return QObject::tr(
      "Every input (*.json *.pcd *.png *.jpg *.jpeg *.bin *.txt *.bag *.mcap);;"
      "Scene files (*.json);;Organized point clouds (*.pcd);;RGB-D pairs: colour and depth images (*.png *.jpg *.jpeg);;"
      "KITTI frames (*.bin *.txt *.png);;ROS recordings (*.bag *.mcap);;All files (*)");
}

QString sessionFileFilter() { return QObject::tr("Groundwork sessions (*.gwsession.json);;JSON (*.json)"); }

}  // namespace gw::ui
