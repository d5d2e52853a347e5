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

fs::path FolderLock::member_lock_file(const fs::path& folder, const std::string& member) {
  const fs::path f = lock_file(folder);  // <parent>/.<name>.lock
  return f.parent_path() / (f.stem().string() + ".locks") / (member + ".lock");
}

FolderLock::FolderLock(const fs::path& folder, const std::string& what, bool wait) {
  std::error_code ec;
  if (fs::exists(folder, ec) && !fs::is_directory(folder, ec))  // refused before anything is made beside it
    throw UsageError(what + " " + folder.string() + ": exists and is not a folder");
  acquire(lock_file(folder), what + " " + folder.string(), wait ? IfBusy::wait : IfBusy::refuse);
}

FolderLock::FolderLock(LockFile, const fs::path& lock_file, const std::string& label, IfBusy if_busy) {
  acquire(lock_file, label, if_busy);
}

std::unique_ptr<FolderLock> FolderLock::member(const fs::path& folder, const std::string& member, const std::string& what,
                                               IfBusy if_busy) {
  if (member.empty() || member.find('/') != std::string::npos || member[0] == '.')
    throw UsageError(what + ": \"" + member + "\" is not a member name");
  std::unique_ptr<FolderLock> l(
      new FolderLock(LockFile{}, member_lock_file(folder, member), what + " " + (folder / member).string(), if_busy));
  if (l->fd_ < 0) l.reset();  // busy, and the caller asked to skip it
  return l;
}

bool FolderLock::acquire(const fs::path& lf, const std::string& label, IfBusy if_busy) {
  std::error_code ec;
  fs::create_directories(lf.parent_path(), ec);
  if (ec) throw UsageError(label + ": cannot create " + lf.parent_path().string() + ": " + ec.message());
  fd_ = ::open(lf.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw UsageError(label + ": cannot open the lock file " + lf.string() + ": " + std::strerror(errno));
  const auto holder = [this] {
    char buf[32] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    return n > 0 ? std::string(buf, std::size_t(n)) : std::string();
  };
  int rc = ::flock(fd_, LOCK_EX | LOCK_NB);
  if (rc != 0 && errno == EWOULDBLOCK && if_busy == IfBusy::wait) {
    const std::string h = holder();
    spdlog::info("{}: waiting for {} to finish with it", label, h.empty() ? "another process" : "pid " + h);
    while ((rc = ::flock(fd_, LOCK_EX)) != 0 && errno == EINTR) {
    }
  }
  if (rc != 0) {
    const int err = errno;
    const std::string h = holder();
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK && if_busy == IfBusy::skip) {
      spdlog::info("{}: in use by {}", label, h.empty() ? "another process" : "pid " + h);
      return false;
    }
    if (err == EWOULDBLOCK)
      throw UsageError(label + ": the folder is in use by another phasebench process" +
                       (h.empty() ? std::string() : " (pid " + h + ")") + "; wait for it to finish, or choose another folder");
    throw UsageError(label + ": cannot lock " + lf.string() + ": " + std::strerror(err));
  }
  // Who holds it, for the other side's message (the lock, not this text, is what excludes).
  const std::string pid = std::to_string(::getpid());
  [[maybe_unused]] const bool noted = ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) == ssize_t(pid.size());
  return true;
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

}  // namespace phasebench
