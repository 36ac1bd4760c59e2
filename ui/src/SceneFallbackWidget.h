#pragma once
// What SceneView shows where OpenGL is not available: the reason, and the scene as a table
// (every frame and tracked body with its position in W), refreshed at most every 100 ms however
// often the model changes. Private to pamc_ui.

#include <QPointer>
#include <QWidget>

class QLabel;
class QTableWidget;
class QTimer;

namespace pamc::ui {

class SceneModel;

class SceneFallbackWidget final : public QWidget {
  Q_OBJECT

 public:
  SceneFallbackWidget(SceneModel* model, const QString& reason, QWidget* parent = nullptr);

  void scheduleRefresh();
  void refreshNow();
  QString reason() const;

 private:
  QPointer<SceneModel> model_;
  QLabel* reason_;
  QTableWidget* table_;
  QTimer* refreshTimer_;
};

}  // namespace pamc::ui
