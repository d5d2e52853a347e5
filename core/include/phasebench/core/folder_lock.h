#pragma once
#include <filesystem>
#include <string>

namespace phasebench {

// One process at a time per output folder: an exclusive flock(2) on a hidden file beside the folder
// (`<parent>/.<name>.lock`, so nothing is added inside the folder a manifest or a copy lists). Held
// while the object lives; the kernel drops it when the process dies, so a killed run leaves no stale
// lock. `what` names the use in the error ("bench --out", "dataset build"). Without `wait` a folder
// in use is a UsageError naming it and the holder's pid; with it the call blocks until it is free.
class FolderLock {
 public:
  FolderLock(const std::filesystem::path& folder, const std::string& what, bool wait = false);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  static std::filesystem::path lock_file(const std::filesystem::path& folder);

 private:
  int fd_ = -1;
};

}  // namespace phasebench
