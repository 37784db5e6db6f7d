// Writing a file so that readers see either the old file or the complete new one, never a torn
// one: write to a temporary name beside the target ("<path>.tmp.<pid>"), flush it to the disk,
// then rename() it over the target (atomic on POSIX within a file system) and flush the
// directory. A failure anywhere removes the temporary and leaves the target untouched.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "tensor/real.hpp"

DG_NAMESPACE_BEGIN

// Calls write(tmp_path), fsyncs tmp_path, renames it to `path` and fsyncs the directory. If
// write throws or the data cannot be flushed, tmp_path is removed and the error propagates
// (naming `path`). Stale temporaries of the same kind of file left in the directory by dead
// processes (see remove_stale_temporaries) are removed first.
void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

// Writes `bytes` (text or binary) to `path` through write_atomically. Every failing system call
// is reported with its reason and names `path` ("cannot write runs/x.bvh: No space left on
// device (free some space, or write elsewhere)"). The one writer of whole files held in memory:
// formats build their bytes first, then call this.
void write_file_atomically(const std::string& path, const std::string& bytes);

// Removes the files "<name>.tmp.<pid>" in `dir` whose writer, process <pid>, no longer runs
// (it was killed mid-write). With a non-empty `extension` (".h5"), only temporaries of names
// ending in it. Returns the paths removed and notes each on stderr.
std::vector<std::string> remove_stale_temporaries(const std::string& dir, const std::string& extension = "");

DG_NAMESPACE_END
