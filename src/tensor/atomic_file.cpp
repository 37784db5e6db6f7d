#include "tensor/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "tensor/error.hpp"

DG_NAMESPACE_BEGIN

namespace fs = std::filesystem;

namespace {

constexpr const char* kTmpInfix = ".tmp.";

// Flushes a file (or a directory) to the disk; "" on success, else why not. A full disk can
// surface only here (delayed allocation), so the result decides whether the rename happens.
std::string fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (directory ? O_DIRECTORY : 0));
  if (fd < 0) return std::strerror(errno);
  std::string why;
  // Some file systems cannot fsync a directory (EINVAL); the rename itself has still happened.
  if (::fsync(fd) != 0 && !(directory && (errno == EINVAL || errno == EROFS))) why = std::strerror(errno);
  ::close(fd);
  return why;
}

// The pid of a temporary name "<name>.tmp.<pid>", or -1 for any other name; *base = <name>.
long pid_of_temporary(const std::string& file_name, std::string* base) {
  const size_t at = file_name.rfind(kTmpInfix);
  if (at == std::string::npos || at == 0) return -1;
  const std::string digits = file_name.substr(at + std::strlen(kTmpInfix));
  if (digits.empty() || digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), ::isdigit)) return -1;
  *base = file_name.substr(0, at);
  return std::stol(digits);
}

bool process_runs(long pid) { return pid > 0 && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM); }

}  // namespace

std::vector<std::string> remove_stale_temporaries(const std::string& dir, const std::string& extension) {
  std::vector<std::string> removed;
  std::error_code ec;
  fs::directory_iterator it(dir.empty() ? "." : dir, ec), end;
  if (ec) return removed;
  for (; it != end; it.increment(ec)) {
    if (ec) break;
    std::error_code tec;
    if (!it->is_regular_file(tec)) continue;
    std::string base;
    const long pid = pid_of_temporary(it->path().filename().string(), &base);
    if (pid < 0 || pid == ::getpid() || process_runs(pid)) continue;
    if (!extension.empty() &&
        (base.size() < extension.size() || base.compare(base.size() - extension.size(), extension.size(), extension) != 0))
      continue;
    if (fs::remove(it->path(), tec)) {
      removed.push_back(it->path().string());
      std::cerr << "removed " << it->path().string() << ", left by process " << pid
                << " which was stopped while writing it\n";
    }
  }
  return removed;
}

void write_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write) {
  const fs::path target(path);
  const std::string dir = target.has_parent_path() ? target.parent_path().string() : std::string(".");
  if (target.has_parent_path() && !fs::exists(target.parent_path()))
    DG_FAIL("cannot write ", path, ": directory ", dir, " does not exist");
  remove_stale_temporaries(dir, target.extension().string());
  const std::string tmp = path + kTmpInfix + std::to_string(::getpid());
  const auto remove_tmp = [&] {
    std::error_code ec;
    fs::remove(tmp, ec);
  };
  try {
    write(tmp);
  } catch (...) {
    remove_tmp();
    throw;
  }
  const std::string unsynced = fsync_path(tmp, false);
  if (!unsynced.empty()) {
    remove_tmp();
    DG_FAIL("cannot write ", path, ": flushing ", tmp, " to the disk failed: ", unsynced,
            " (free some space, or write elsewhere)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    remove_tmp();
    DG_FAIL("cannot rename ", tmp, " to ", path, ": ", why);
  }
  const std::string dir_unsynced = fsync_path(dir, true);
  DG_CHECK(dir_unsynced.empty(), "wrote ", path, " but cannot flush its directory ", dir, ": ", dir_unsynced);
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_atomically(path, [&](const std::string& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) DG_FAIL("cannot write ", path, ": ", std::strerror(errno));
    // write() may take part of the buffer (a signal, a nearly full disk): loop until all is written.
    for (size_t done = 0; done < bytes.size();) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = n < 0 ? std::strerror(errno) : "the disk took no more bytes";
        ::close(fd);
        DG_FAIL("cannot write ", path, ": ", why, " (free some space, or write elsewhere)");
      }
      done += static_cast<size_t>(n);
    }
    if (::close(fd) != 0) DG_FAIL("cannot write ", path, ": ", std::strerror(errno), " (free some space, or write elsewhere)");
  });
}

DG_NAMESPACE_END
