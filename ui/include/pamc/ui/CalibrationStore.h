#pragma once
// The calibrations the operator has kept, and the one in force. Saved results are pamc-result/1
// files in a history folder, one new file per save (named after its creation time, never
// overwriting, even when another writer takes the name at the same moment: a clash gets a numeric
// suffix; NewFile.h), written whole by core::writeResult before it is published. The
// active calibration is the X_WB that the 3D view and teleoperation use; applying one emits
// activeChanged().
//
// Usage: CalibrationStore store(folder); QString path = store.save(result, &error);
// store.apply(result, path); store.active(); store.newestSaved().
// GUI thread only.

#include "pamc/core/CalibrationResult.h"

#include <QDateTime>
#include <QObject>
#include <QString>

#include <optional>

namespace pamc::ui {

struct ActiveCalibration {
  core::CalibrationResult result;
  QString path;         // the file it came from or was saved to; empty if never saved
  QDateTime appliedAt;  // when it was made active (UTC)
};

class CalibrationStore : public QObject {
  Q_OBJECT

 public:
  explicit CalibrationStore(const QString& historyFolder, QObject* parent = nullptr);

  QString historyFolder() const { return folder_; }
  void setHistoryFolder(const QString& folder) { folder_ = folder; }

  // Writes a new file in the history folder (created if missing); its path, or empty with the
  // reason in *error.
  QString save(const core::CalibrationResult& result, QString* error = nullptr);
  // The newest readable result in the history folder (by file name, which orders by time).
  std::optional<std::pair<core::CalibrationResult, QString>> newestSaved() const;
  int savedCount() const;

  void apply(const core::CalibrationResult& result, const QString& path = QString());
  // Reads the file and applies it; false with the reason (file, key) in *error.
  bool applyFile(const QString& path, QString* error = nullptr);
  void clearActive();
  const std::optional<ActiveCalibration>& active() const { return active_; }

  // "Active: X_WB from pamc (pamc-20261213T180000Z.json), made 3 min ago" or "No calibration active".
  QString statusText(const QDateTime& nowUtc = QDateTime::currentDateTimeUtc()) const;

 signals:
  void activeChanged();
  void saved(const QString& path);

 private:
  QString folder_;
  std::optional<ActiveCalibration> active_;
};

// "just now", "42 s", "3 min", "2 h 5 min", "3 d".
QString describeAge(qint64 seconds);

}  // namespace pamc::ui
