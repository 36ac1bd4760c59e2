#pragma once
// Files that are only ever added to a folder, never replaced: the calibration history and the
// takes (CalibrationStore, TakesPanel). A new file is named from a creation stamp and a stem,
// "<stem>.json", and on a clash "<stem>-2.json", "<stem>-3.json", ...; it is written whole to a
// temporary file in the same folder first (by the format's own atomic writer), then published
// under its final name with link(2), which fails rather than replace a name that exists, even
// one another writer took a moment ago (renameat2(RENAME_NOREPLACE) where the file system has
// no hard links). Readers never see a partial file, and no saved file is ever overwritten.
//
//   QString error;
//   const QString path = writeNewFile(folder, fileStamp(created) + "-dolly-left", ".json",
//                                     [&](const std::filesystem::path& tmp) { core::writeTake(tmp, take); }, &error);
//
// Thread-safe (no shared state); the folder is created when missing.

#include <QDateTime>
#include <QString>

#include <filesystem>
#include <functional>

namespace pamc::ui {

// The stamp that starts a new file's name: "20261213T180000Z" (UTC, to the second).
QString fileStamp(const QDateTime& when);
// An ISO 8601 time ("2026-12-13T18:00:00Z") as a file stamp; now when it does not parse.
QString fileStamp(const QString& isoTime);
// A file-name-safe slug of a name: lower case ASCII letters and digits, runs of anything else as
// one '-', at most 40 characters, "take" when nothing is left ("Dolly left #2" -> "dolly-left-2").
QString fileSlug(const QString& name, const QString& fallback = QStringLiteral("take"));

// Writes a new file `stem + extension` in `folder` (or stem-N + extension on a clash) through
// `write` (which must write the whole file to the path it is given, and throw on failure), and
// returns its path; empty with the reason (folder or file named) in *error.
QString writeNewFile(const QString& folder, const QString& stem, const QString& extension,
                     const std::function<void(const std::filesystem::path& tmp)>& write, QString* error = nullptr);

}  // namespace pamc::ui
