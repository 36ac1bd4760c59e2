#include "pamc/ui/NewFile.h"

#include <QDir>
#include <QObject>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <random>

#include <fcntl.h>
#include <unistd.h>

namespace pamc::ui {

QString fileStamp(const QDateTime& when) { return when.toUTC().toString(QStringLiteral("yyyyMMdd'T'HHmmss'Z'")); }

QString fileStamp(const QString& isoTime) {
  QDateTime created = QDateTime::fromString(isoTime, Qt::ISODateWithMs);
  if (!created.isValid()) created = QDateTime::fromString(isoTime, Qt::ISODate);
  return fileStamp(created.isValid() ? created : QDateTime::currentDateTimeUtc());
}

QString fileSlug(const QString& name, const QString& fallback) {
  QString slug;
  for (const QChar c : name.toLower()) {
    if ((c >= QLatin1Char('a') && c <= QLatin1Char('z')) || (c >= QLatin1Char('0') && c <= QLatin1Char('9'))) {
      slug += c;
    } else if (!slug.isEmpty() && !slug.endsWith(QLatin1Char('-'))) {
      slug += QLatin1Char('-');
    }
    if (slug.size() >= 40) break;
  }
  while (slug.endsWith(QLatin1Char('-'))) slug.chop(1);
  return slug.isEmpty() ? fallback : slug;
}

namespace {

// Publishes `tmp` as `target` unless `target` exists: 0, or the errno.
int publishNoReplace(const std::filesystem::path& tmp, const std::filesystem::path& target) {
  if (::link(tmp.c_str(), target.c_str()) == 0) return 0;
  const int linkError = errno;
  if (linkError != EPERM && linkError != EOPNOTSUPP && linkError != ENOSYS) return linkError;
  // No hard links here (some FUSE and FAT file systems): the rename that refuses to replace.
  if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0) return 0;
  return errno;
}

}  // namespace

QString writeNewFile(const QString& folder, const QString& stem, const QString& extension,
                     const std::function<void(const std::filesystem::path& tmp)>& write, QString* error) {
  auto fail = [error](const QString& why) {
    if (error) *error = why;
    return QString();
  };
  if (!QDir().mkpath(folder)) return fail(QObject::tr("%1: cannot create the folder").arg(folder));
  const QDir dir(folder);
  // Hidden and without the extension: never listed as a saved file while it is written.
  std::random_device entropy;
  const std::filesystem::path tmp =
      dir.filePath(QStringLiteral(".%1.part-%2-%3").arg(stem).arg(::getpid()).arg(entropy())).toStdString();
  try {
    write(tmp);
  } catch (const std::exception& e) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return fail(QString::fromUtf8(e.what()));
  }
  QString path;
  int result = EEXIST;
  for (int n = 1; result == EEXIST && n < 10000; ++n) {
    path = dir.filePath(n == 1 ? stem + extension : QStringLiteral("%1-%2%3").arg(stem).arg(n).arg(extension));
    result = publishNoReplace(tmp, path.toStdString());
  }
  std::error_code ignored;
  std::filesystem::remove(tmp, ignored);  // the published name keeps the content (or renameat2 moved it)
  if (result != 0)
    return fail(QObject::tr("%1: cannot save: %2").arg(path, QString::fromUtf8(std::strerror(result))));
  return path;
}

}  // namespace pamc::ui
