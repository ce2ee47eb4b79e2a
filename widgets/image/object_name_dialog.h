// The operator's naming of an object: a small dialog (name, fragile) opened from a marker on the
// image or in the 3D view, whose answer goes to the workbench as one undoable edit.
#pragma once

#include <QDialog>

class QCheckBox;
class QLineEdit;

namespace gw::ui {

class SceneFacet;

class ObjectNameDialog : public QDialog {
  Q_OBJECT

 public:
  ObjectNameDialog(const QString& name, bool fragile, QWidget* parent = nullptr);
  QString name() const;
  bool fragile() const;
  QLineEdit& nameEdit() { return *name_; }
  QCheckBox& fragileBox() { return *fragile_; }

 private:
  QLineEdit* name_;
  QCheckBox* fragile_;
};

// Opens the dialog for object `objectIndex` of the workbench's scene and applies the answer
// (SceneFacet::renameObject); false when cancelled or refused (the workbench says why).
bool editObjectName(QWidget* parent, SceneFacet& scene, int objectIndex);

}  // namespace gw::ui
