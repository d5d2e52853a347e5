#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <memory>
#include <thread>

#include "phasebench/core/atomic_file.h"
#include "phasebench/core/folder_lock.h"
#include "phasebench/core/error.h"
#include "phasebench/core/rng.h"
#include "phasebench/core/sha256.h"

using namespace phasebench;

TEST(Sha256, FipsVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Rng, SameSeedSameStreamDifferentSeedDifferent) {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) {
    auto x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
  }
}

TEST(Rng, NormalAndPoissonMoments) {
  Rng r(7);
  const int n = 200000;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    double v = r.normal();
    s += v;
    s2 += v * v;
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
  for (double lam : {0.5, 4.0, 37.0, 900.0}) {
    double m = 0, m2 = 0;
    for (int i = 0; i < n; ++i) {
      double v = double(r.poisson(lam));
      m += v;
      m2 += v * v;
    }
    m /= n;
    double var = m2 / n - m * m;
    EXPECT_NEAR(m, lam, 5 * std::sqrt(lam / n)) << lam;
    EXPECT_NEAR(var / lam, 1.0, 0.03) << lam;
  }
}

namespace {
std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("phasebench_lock_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}
}  // namespace

TEST(FolderLock, ASecondUserIsRefusedNamingTheFolderAndTheHolder) {
  const auto root = fresh_dir("second");
  const auto d = root / "run";
  EXPECT_EQ(FolderLock::lock_file(d), root / ".run.lock");
  EXPECT_EQ(FolderLock::lock_file(d / ""), root / ".run.lock");  // a trailing slash names the same folder
  {
    const FolderLock a(d, "bench --out");
    try {
      const FolderLock b(d, "bench --out");
      ADD_FAILURE() << "a folder in use was locked twice";
    } catch (const UsageError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("bench --out " + d.string()), std::string::npos) << m;
      EXPECT_NE(m.find("in use"), std::string::npos) << m;
      EXPECT_NE(m.find("pid " + std::to_string(::getpid())), std::string::npos) << m;
    }
    EXPECT_FALSE(std::filesystem::exists(d / ".run.lock"));  // nothing is added inside the folder
  }
  EXPECT_NO_THROW(FolderLock(d, "bench --out"));  // released with its holder
  write_text_atomic(root / "file", "x");
  EXPECT_THROW(FolderLock(root / "file", "dataset build"), UsageError);
  EXPECT_FALSE(std::filesystem::exists(root / ".file.lock"));  // nothing is made beside a file given as a folder
  std::filesystem::remove_all(root);
}

TEST(FolderLock, WaitingBlocksUntilTheHolderLetsGo) {
  const auto root = fresh_dir("wait");
  std::atomic<bool> released{false};
  auto a = std::make_unique<FolderLock>(root / "set", "dataset build");
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    released = true;  // before the release: the waiter can only get the lock after this
    a.reset();
  });
  {
    const FolderLock b(root / "set", "dataset build", true);
    EXPECT_TRUE(released);
  }
  t.join();
  std::filesystem::remove_all(root);
}

TEST(FolderLock, AMemberIsLockedBesideTheFolderAndABusyOneCanBeSkipped) {
  const auto root = fresh_dir("member");
  const auto set = root / "render";
  EXPECT_EQ(FolderLock::member_lock_file(set, "fcn-0003"), root / ".render.locks" / "fcn-0003.lock");
  {
    const auto a = FolderLock::member(set, "fcn-0003", "render", FolderLock::IfBusy::refuse);
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(FolderLock::member(set, "fcn-0003", "render", FolderLock::IfBusy::skip), nullptr);
    try {
      FolderLock::member(set, "fcn-0003", "render", FolderLock::IfBusy::refuse);
      ADD_FAILURE() << "a member in use was locked twice";
    } catch (const UsageError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find((set / "fcn-0003").string()), std::string::npos) << m;
      EXPECT_NE(m.find("pid " + std::to_string(::getpid())), std::string::npos) << m;
    }
    EXPECT_NE(FolderLock::member(set, "fcn-0004", "render", FolderLock::IfBusy::skip), nullptr);  // members are independent
    const FolderLock whole(set, "render manifest");  // and independent of the folder's own lock
  }
  EXPECT_NE(FolderLock::member(set, "fcn-0003", "render", FolderLock::IfBusy::skip), nullptr);  // released with its holder
  EXPECT_FALSE(std::filesystem::exists(set));  // nothing is made inside (or as) the folder
  EXPECT_THROW(FolderLock::member(set, "../x", "render", FolderLock::IfBusy::skip), UsageError);
  EXPECT_THROW(FolderLock::member(set, "", "render", FolderLock::IfBusy::skip), UsageError);
  std::filesystem::remove_all(root);
}

TEST(FolderLock, AKilledHolderLeavesNoStaleLock) {
  const auto root = fresh_dir("killed");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const FolderLock held(root / "run", "bench --out");
    const char c = 1;
    [[maybe_unused]] const auto w = ::write(ready[1], &c, 1);
    for (;;) ::pause();
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_THROW(FolderLock(root / "run", "bench --out"), UsageError);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_NO_THROW(FolderLock(root / "run", "bench --out"));
  ::close(ready[0]);
  ::close(ready[1]);
  std::filesystem::remove_all(root);
}
