// The name-and-fragile dialog and the one call both views make to rename an object.
#include "image/object_name_dialog.h"

#include "session/scene_facet.h"

#include <QCheckBox>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLineEdit>

namespace gw::ui {

ObjectNameDialog::ObjectNameDialog(const QString& name, bool fragile, QWidget* parent) : QDialog(parent) {
  setObjectName(QStringLiteral("objectNameDialog"));
  setWindowTitle(tr("Name object"));
  auto* form = new QFormLayout(this);
  name_ = new QLineEdit(name, this);
  name_->setObjectName(QStringLiteral("objectName"));
  name_->setMaxLength(64);
  name_->selectAll();
  form->addRow(tr("Name"), name_);
  fragile_ = new QCheckBox(tr("Fragile (gentle grasp force)"), this);
  fragile_->setObjectName(QStringLiteral("objectFragile"));
  fragile_->setChecked(fragile);
  form->addRow(QString(), fragile_);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
}

QString ObjectNameDialog::name() const { return name_->text().trimmed(); }
bool ObjectNameDialog::fragile() const { return fragile_->isChecked(); }

bool editObjectName(QWidget* parent, SceneFacet& edits, int objectIndex) {
  const auto scene = edits.current();
  if (!scene || objectIndex < 0 || objectIndex >= static_cast<int>(scene->markers().size())) return false;
  const segmentation::ObjectInfo& object = scene->markers()[static_cast<std::size_t>(objectIndex)].object;
  ObjectNameDialog dialog(QString::fromStdString(object.name), object.fragile, parent);
  if (dialog.exec() != QDialog::Accepted) return false;
  return static_cast<bool>(edits.renameObject(objectIndex, dialog.name(), dialog.fragile()));
}

}  // namespace gw::ui
