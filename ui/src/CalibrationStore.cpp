#include "pamc/ui/CalibrationStore.h"

#include "pamc/core/Formats.h"
#include "pamc/ui/NewFile.h"

#include <QDir>
#include <QFileInfo>

#include <exception>

namespace pamc::ui {

namespace {

QStringList historyFiles(const QString& folder) {
  return QDir(folder).entryList({QStringLiteral("*.json")}, QDir::Files, QDir::Name);
}

// The time a result was created, or the file's modification time.
QDateTime createdAt(const ActiveCalibration& active) {
  QDateTime created = QDateTime::fromString(QString::fromStdString(active.result.created), Qt::ISODate);
  if (created.isValid()) return created.toUTC();
  return active.appliedAt;
}

}  // namespace

QString describeAge(qint64 seconds) {
  if (seconds < 5) return QObject::tr("just now");
  if (seconds < 60) return QObject::tr("%1 s").arg(seconds);
  if (seconds < 3600) return QObject::tr("%1 min").arg(seconds / 60);
  if (seconds < 86400) return QObject::tr("%1 h %2 min").arg(seconds / 3600).arg((seconds % 3600) / 60);
  return QObject::tr("%1 d").arg(seconds / 86400);
}

CalibrationStore::CalibrationStore(const QString& historyFolder, QObject* parent)
    : QObject(parent), folder_(historyFolder) {}

QString CalibrationStore::save(const core::CalibrationResult& result, QString* error) {
  // Named after the result's creation time (20261213T180000Z); never over an existing file.
  const QString base = QString::fromStdString(result.method) + QLatin1Char('-') +
                       fileStamp(QString::fromStdString(result.created));
  const QString path = writeNewFile(
      folder_, base, QStringLiteral(".json"), [&](const std::filesystem::path& tmp) { core::writeResult(tmp, result); },
      error);
  if (path.isEmpty()) return {};
  emit saved(path);
  return path;
}

std::optional<std::pair<core::CalibrationResult, QString>> CalibrationStore::newestSaved() const {
  const QStringList files = historyFiles(folder_);
  // Names start with the method, so order by the files' own creation stamps, newest first.
  std::vector<std::pair<core::CalibrationResult, QString>> readable;
  for (const QString& name : files) {
    const QString path = QDir(folder_).filePath(name);
    try {
      readable.emplace_back(core::readResult(path.toStdString()), path);
    } catch (const std::exception&) {
      continue;  // not a result file: it does not count as history
    }
  }
  if (readable.empty()) return std::nullopt;
  auto newest = readable.begin();
  for (auto it = readable.begin(); it != readable.end(); ++it)
    if (it->first.created >= newest->first.created) newest = it;
  return *newest;
}

int CalibrationStore::savedCount() const { return static_cast<int>(historyFiles(folder_).size()); }

void CalibrationStore::apply(const core::CalibrationResult& result, const QString& path) {
  active_ = ActiveCalibration{result, path, QDateTime::currentDateTimeUtc()};
  emit activeChanged();
}

bool CalibrationStore::applyFile(const QString& path, QString* error) {
  try {
    apply(core::readResult(path.toStdString()), path);
    return true;
  } catch (const std::exception& e) {
    if (error) *error = QString::fromUtf8(e.what());
    return false;
  }
}

void CalibrationStore::clearActive() {
  if (!active_) return;
  active_.reset();
  emit activeChanged();
}

QString CalibrationStore::statusText(const QDateTime& nowUtc) const {
  if (!active_) return tr("No calibration active");
  const QString file = active_->path.isEmpty() ? tr("not saved") : QFileInfo(active_->path).fileName();
  const qint64 age = std::max<qint64>(0, createdAt(*active_).secsTo(nowUtc));
  const QString when = age < 5 ? tr("made just now") : tr("made %1 ago").arg(describeAge(age));
  return tr("Active: X_WB from %1 (%2), %3").arg(QString::fromStdString(active_->result.method), file, when);
}

}  // namespace pamc::ui
