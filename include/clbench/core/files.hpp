#pragma once
/// \file File helpers that never leave a half-written result behind, and never destroy
/// what they were not asked to replace.
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace clb {

/// Writes `content` to `path` atomically: to a temporary file in the same folder, flushed,
/// then renamed over `path`. Creates missing parent folders. Throws FileError.
void writeFileAtomic(const std::filesystem::path& path, std::string_view content);

/// Reads a whole file. Throws FileError when it cannot be read.
std::string readFile(const std::filesystem::path& path);

/// `path` made absolute and lexically normal, without a trailing separator: `runs/x/`,
/// `./runs/x` and `runs/y/../x` all name the same output.
std::filesystem::path normalizedOutputPath(const std::filesystem::path& path);

/// The folders above a path that do not exist yet: created by create(), and removed again
/// (innermost first, while empty) when the object goes without keep(), so a command that
/// fails leaves no folder it made.
class CreatedParents {
 public:
  explicit CreatedParents(const std::filesystem::path& path);
  ~CreatedParents();
  CreatedParents(const CreatedParents&) = delete;
  CreatedParents& operator=(const CreatedParents&) = delete;
  /// Creates them. Throws FileError naming the folder that cannot be made.
  void create();
  /// The command succeeded: the folders stay.
  void keep() { folders_.clear(); }

 private:
  std::vector<std::filesystem::path> folders_;  ///< outermost first
  std::size_t created_ = 0;
};

/// One writer per output: an exclusive lock (flock(2)) on a lock file, created when
/// missing and removed on release. A second process asking for the same lock fails at
/// once, with the holder's pid in the message; it never waits.
class FileLock {
 public:
  /// Takes the lock on `lock_file`; throws FileError naming `what` (the output it guards)
  /// when another process holds it or the file cannot be created.
  FileLock(std::filesystem::path lock_file, const std::string& what);
  ~FileLock();
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&&) = delete;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  const std::filesystem::path& path() const { return path_; }

  /// Whether a process holds the lock on `lock_file` now (false when the file is absent).
  static bool isHeld(const std::filesystem::path& lock_file);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

/// A directory output written as a whole. The constructor checks, before any work, that
/// the target can be written, and takes its lock (`TARGET.lock` beside it): the target is
/// refused when it is `/`, the working directory or one of its parents, an existing
/// non-directory, or a non-empty directory that `replaceable` does not recognise as an
/// earlier output of the same kind (unless `force`). Missing parents are created. The
/// caller fills `staging()` (a fresh folder `TARGET.partial.PID` beside the target);
/// commit() then swaps it into place in one rename (an earlier output is exchanged
/// atomically and removed). Without commit() the destructor removes the staging folder,
/// the lock and the parents it created, so a failed command leaves nothing behind.
class OutputDirectory {
 public:
  using Recognizer = std::function<bool(const std::filesystem::path&)>;

  /// `what` names the kind of output in messages ("run directory", "sequence folder").
  /// Throws FileError naming the path and what is wrong.
  OutputDirectory(const std::filesystem::path& target, std::string what, Recognizer replaceable,
                  bool force);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  const std::filesystem::path& target() const { return target_; }
  const std::filesystem::path& staging() const { return staging_; }
  /// Moves the staging folder into place. Throws FileError.
  void commit();

 private:
  void cleanUp() noexcept;

  std::filesystem::path target_;
  std::filesystem::path staging_;
  std::string what_;
  CreatedParents parents_;      ///< destroyed after lock_, whose file lives in them
  std::vector<FileLock> lock_;  ///< one element (FileLock is move-only)
  bool committed_ = false;
};

}  // namespace clb
