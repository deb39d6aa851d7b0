// The file helpers that guard outputs: normalized paths, one writer per output, a
// directory output that is checked first, written whole and never destroys.
#include "clbench/core/files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "clbench/core/error.hpp"
#include "common/scratch_dir.hpp"

namespace clb {
namespace {
namespace fs = std::filesystem;

class OutputFiles : public testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    cwd_ = fs::current_path();
  }
  void TearDown() override {
    fs::current_path(cwd_);
    ScratchDirTest::TearDown();
  }
  static bool onlyRunFiles(const fs::path& dir) { return fs::exists(dir / "summary.json"); }
  fs::path cwd_;
};

TEST_F(OutputFiles, OutputPathsAreNormalizedWithoutATrailingSeparator) {
  fs::current_path(root_);
  EXPECT_EQ(normalizedOutputPath("x/"), root_ / "x");
  EXPECT_EQ(normalizedOutputPath("./x//"), root_ / "x");
  EXPECT_EQ(normalizedOutputPath("y/../x"), root_ / "x");
  EXPECT_EQ(normalizedOutputPath("/a/b/"), fs::path("/a/b"));
  EXPECT_EQ(normalizedOutputPath("."), root_);
  EXPECT_THROW(normalizedOutputPath(""), FileError);
}

TEST_F(OutputFiles, ALockHasOneHolderAndIsRemovedWithIt) {
  const fs::path lock_file = root_ / "out.lock";
  {
    FileLock first(lock_file, "out");
    EXPECT_TRUE(fs::exists(lock_file));
    try {
      FileLock second(lock_file, "out");
      FAIL() << "a second holder";
    } catch (const FileError& e) {
      EXPECT_NE(
          std::string(e.what()).find("out: is being written by another clbench process (pid " +
                                     std::to_string(::getpid()) + ")"),
          std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(lock_file));
  FileLock again(lock_file, "out");  // free once released
}

TEST_F(OutputFiles, AnOutputIsWrittenWholeIntoANewFolder) {
  const fs::path target = root_ / "a" / "b" / "run";
  {
    OutputDirectory out(target, "run directory", onlyRunFiles, false);
    EXPECT_EQ(out.staging().parent_path(), target.parent_path());
    EXPECT_TRUE(fs::exists(target.string() + ".lock"));
    EXPECT_FALSE(fs::exists(target));
    writeFileAtomic(out.staging() / "summary.json", "{}\n");
    out.commit();
  }
  EXPECT_EQ(entries(target), std::vector<std::string>{"summary.json"});
  EXPECT_EQ(entries(target.parent_path()),
            std::vector<std::string>{"run"});  // no lock, no staging left
}

TEST_F(OutputFiles, AFailedCommandLeavesNothingBehind) {
  const fs::path target = root_ / "a" / "b" / "run";
  {
    OutputDirectory out(target, "run directory", onlyRunFiles, false);
    writeFileAtomic(out.staging() / "half.tum", "1 2 3\n");
    // no commit: the command failed (an exception, a full disk)
  }
  EXPECT_TRUE(entries(root_).empty()) << "the parents it made, its lock or staging folder stay";
}

TEST_F(OutputFiles, AnEarlierOutputIsReplacedWholeAndAForeignOneOnlyWithForce) {
  const fs::path target = root_ / "run";
  writeFileAtomic(target / "summary.json", "old\n");
  writeFileAtomic(target / "stale.png", "old\n");
  {
    OutputDirectory out(target, "run directory", onlyRunFiles, false);
    writeFileAtomic(out.staging() / "summary.json", "new\n");
    out.commit();
  }
  EXPECT_EQ(entries(target),
            std::vector<std::string>{"summary.json"});  // not merged with the old files
  EXPECT_EQ(readFile(target / "summary.json"), "new\n");
  EXPECT_EQ(entries(root_), std::vector<std::string>{"run"});

  const fs::path mine = root_ / "mine";
  writeFileAtomic(mine / "notes.txt", "keep\n");
  EXPECT_THROW(OutputDirectory(mine, "run directory", onlyRunFiles, false), FileError);
  EXPECT_EQ(readFile(mine / "notes.txt"), "keep\n");
  {
    OutputDirectory out(mine, "run directory", onlyRunFiles, /*force=*/true);
    writeFileAtomic(out.staging() / "summary.json", "new\n");
    out.commit();
  }
  EXPECT_EQ(entries(mine), std::vector<std::string>{"summary.json"});
}

TEST_F(OutputFiles, NeverTheWorkingDirectoryItsParentsTheRootOrANonDirectory) {
  const fs::path work = root_ / "work";
  writeFileAtomic(work / "keep.txt", "keep\n");
  fs::current_path(work);
  for (const fs::path& target :
       {fs::path("."), fs::path("./"), fs::path(".."), root_, fs::path("/")}) {
    EXPECT_THROW(OutputDirectory(target, "run directory", nullptr, /*force=*/true), FileError)
        << target;
  }
  EXPECT_THROW(OutputDirectory(work / "keep.txt", "run directory", nullptr, true), FileError);
  fs::create_symlink(work, root_ / "link");
  EXPECT_THROW(OutputDirectory(root_ / "link", "run directory", nullptr, true), FileError);
  EXPECT_EQ(readFile(work / "keep.txt"), "keep\n");
  EXPECT_EQ(entries(work), std::vector<std::string>{"keep.txt"});
}

TEST_F(OutputFiles, AStagingFolderOfADeadWriterIsCleared) {
  const fs::path target = root_ / "run";
  // what a killed writer left: its staging folder, with the marker
  const fs::path stale = root_ / "run.partial.999999";
  writeFileAtomic(stale / ".clbench-staging", "");
  writeFileAtomic(stale / "summary.json", "half\n");
  // a folder of the user's that only looks alike keeps its files
  writeFileAtomic(root_ / "run.partial.notes" / "notes.txt", "keep\n");
  {
    OutputDirectory out(target, "run directory", onlyRunFiles, false);
    out.commit();
  }
  EXPECT_EQ(entries(root_), (std::vector<std::string>{"run", "run.partial.notes"}));
  EXPECT_TRUE(entries(target).empty());
}

TEST_F(OutputFiles, AFileWriteNamesAFileAndLeavesNoFolderWhenItFails) {
  EXPECT_THROW(writeFileAtomic(root_ / "new" / "", "x"), FileError);
  EXPECT_FALSE(fs::exists(root_ / "new"));
  fs::create_directories(root_ / "dir");
  EXPECT_THROW(writeFileAtomic(root_ / "a" / "b" / ".." / "..", "x"), FileError);
  EXPECT_THROW(writeFileAtomic(root_ / "dir", "x"),
               FileError);  // a folder is not overwritten by a file
  EXPECT_EQ(entries(root_), std::vector<std::string>{"dir"});
}

TEST_F(OutputFiles, ReadingAFolderIsAnError) {
  try {
    (void)readFile(root_);
    FAIL() << "a folder read as an empty file";
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), root_.string() + ": is a directory, not a file");
  }
}

}  // namespace
}  // namespace clb
