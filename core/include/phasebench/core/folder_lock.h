#pragma once
#include <filesystem>
#include <memory>
#include <string>

namespace phasebench {

// One process at a time per output folder: an exclusive flock(2) on a hidden file beside the folder
// (`<parent>/.<name>.lock`, so nothing is added inside the folder a manifest or a copy lists). Held
// while the object lives; the kernel drops it when the process dies, so a killed run leaves no stale
// lock. `what` names the use in the error ("bench --out", "dataset build"). Without `wait` a folder
// in use is a UsageError naming it and the holder's pid; with it the call blocks until it is free.
class FolderLock {
 public:
  enum class IfBusy { refuse, wait, skip };
  FolderLock(const std::filesystem::path& folder, const std::string& what, bool wait = false);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  static std::filesystem::path lock_file(const std::filesystem::path& folder);

  // One member of a folder (a scene of a render set that several processes share out), locked in a
  // hidden folder beside it (`<parent>/.<name>.locks/<member>.lock`), so the folder itself holds only
  // what its manifest lists. With IfBusy::skip a member another process holds gives nullptr.
  static std::unique_ptr<FolderLock> member(const std::filesystem::path& folder, const std::string& member,
                                            const std::string& what, IfBusy if_busy);
  static std::filesystem::path member_lock_file(const std::filesystem::path& folder, const std::string& member);

 private:
  struct LockFile {};
  FolderLock(LockFile, const std::filesystem::path& lock_file, const std::string& label, IfBusy if_busy);
  bool acquire(const std::filesystem::path& lock_file, const std::string& label, IfBusy if_busy);
  int fd_ = -1;
};

}  // namespace phasebench
