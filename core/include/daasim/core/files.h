#pragma once
// Whole-file reads and writes with errors that name the path, and the clean-up of what a
// killed daasim left beside its outputs.

#include <string>

namespace daasim {

// The bytes of the file at `path`. Throws daasim::Error naming the path when it is
// missing, unreadable or a directory ("is a directory, expected a file").
std::string ReadFile(const std::string& path);

// Writes `contents` to `path` through "<path>.tmp-<pid>" beside it and a rename, so a
// reader sees the old file or the new one, never half of one. On any failure (open,
// write, rename) the temporary file is removed and daasim::Error names the path. Stale
// "<path>.tmp-<pid>" files of processes that no longer run are removed first.
void WriteFileAtomically(const std::string& path, const std::string& contents);

// Removes the siblings of `path` named "<name of path><tag><pid>" (tag ".partial-",
// ".tmp-", ...) whose process no longer runs; leaves those of live processes and of this
// one. Best effort: what cannot be removed stays.
void RemoveStaleSiblings(const std::string& path, const std::string& tag);

}  // namespace daasim
