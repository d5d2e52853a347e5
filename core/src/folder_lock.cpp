#include "phasebench/core/folder_lock.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "phasebench/core/error.h"

namespace phasebench {
namespace fs = std::filesystem;

fs::path FolderLock::lock_file(const fs::path& folder) {
  fs::path f = fs::absolute(folder).lexically_normal();
  if (f.filename().empty()) f = f.parent_path();  // "out/leaderboard/" names the same folder
  return f.parent_path() / ("." + f.filename().string() + ".lock");
}

FolderLock::FolderLock(const fs::path& folder, const std::string& what, bool wait) {
  const fs::path lf = lock_file(folder);
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))  // refused before anything is made beside it
    throw UsageError(what + " " + folder.string() + ": exists and is not a folder");
  fs::create_directories(lf.parent_path(), ec);
  if (ec) throw UsageError(what + " " + folder.string() + ": cannot create " + lf.parent_path().string() + ": " + ec.message());
  fd_ = ::open(lf.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw UsageError(what + " " + folder.string() + ": cannot open the lock file " + lf.string() + ": " + std::strerror(errno));
  const auto holder = [this] {
    char buf[32] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    return n > 0 ? std::string(buf, std::size_t(n)) : std::string();
  };
  int rc = ::flock(fd_, LOCK_EX | LOCK_NB);
  if (rc != 0 && errno == EWOULDBLOCK && wait) {
    const std::string h = holder();
    spdlog::info("{} {}: waiting for {} to finish with it", what, folder.string(), h.empty() ? "another process" : "pid " + h);
    while ((rc = ::flock(fd_, LOCK_EX)) != 0 && errno == EINTR) {
    }
  }
  if (rc != 0) {
    const int err = errno;
    const std::string h = holder();
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw UsageError(what + " " + folder.string() + ": the folder is in use by another phasebench process" +
                       (h.empty() ? std::string() : " (pid " + h + ")") + "; wait for it to finish, or choose another folder");
    throw UsageError(what + " " + folder.string() + ": cannot lock " + lf.string() + ": " + std::strerror(err));
  }
  // Who holds it, for the other side's message (the lock, not this text, is what excludes).
  const std::string pid = std::to_string(::getpid());
  [[maybe_unused]] const bool noted = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == ssize_t(pid.size());
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

}  // namespace phasebench
