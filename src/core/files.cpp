#include "clbench/core/files.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "clbench/core/error.hpp"

namespace clb {
namespace fs = std::filesystem;

CreatedParents::CreatedParents(const fs::path& path) {
  std::error_code ec;
  for (fs::path p = path.parent_path(); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    folders_.insert(folders_.begin(), p);
    if (!p.has_relative_path()) break;
  }
}

void CreatedParents::create() {
  std::error_code ec;
  for (; created_ < folders_.size(); ++created_) {
    const fs::path& p = folders_[created_];
    if (!fs::create_directory(p, ec) && ec) {
      throw FileError(p.string(), "cannot create folder: " + ec.message());
    }
  }
}

CreatedParents::~CreatedParents() {
  std::error_code ec;
  for (std::size_t i = std::min(created_, folders_.size()); i-- > 0;) {
    if (!fs::remove(folders_[i], ec)) break;  // only while empty
  }
}

void writeFileAtomic(const fs::path& path, std::string_view content) {
  if (!path.has_filename() || path.filename() == "." || path.filename() == "..") {
    throw FileError(path.string(), "names a folder, not a file");
  }
  CreatedParents parents(path);  // removed again if the write fails
  parents.create();
  static std::atomic<unsigned> counter{0};
  const fs::path tmp =
      path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(path.string(), std::string("cannot write: ") + std::strerror(errno));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw FileError(path.string(), std::string("cannot write: ") + std::strerror(err));
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw FileError(path.string(), std::string("cannot flush: ") + std::strerror(err));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw FileError(path.string(), std::string("cannot rename into place: ") + std::strerror(err));
  }
  parents.keep();
}

std::string readFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw FileError(path.string(), "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot read file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

fs::path normalizedOutputPath(const fs::path& path) {
  if (path.empty()) throw FileError("(empty path)", "an output path must not be empty");
  fs::path p = fs::absolute(path).lexically_normal();
  while (!p.has_filename() && p.has_relative_path()) p = p.parent_path();  // "dir/" -> "dir"
  return p;
}

// ---------------------------------------------------------------------------------------
// FileLock

FileLock::FileLock(fs::path lock_file, const std::string& what) : path_(std::move(lock_file)) {
  for (int attempt = 0; attempt < 10; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
      throw FileError(path_.string(),
                      std::string("cannot create the lock file: ") + std::strerror(errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      if (err != EWOULDBLOCK) {
        throw FileError(path_.string(), std::string("cannot lock: ") + std::strerror(err));
      }
      std::string holder(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      throw FileError(what, "is being written by another clbench process" +
                                (holder.empty() ? std::string() : " (pid " + holder + ")") +
                                "; its lock is " + path_.string());
    }
    // the holder before us may have removed the file after we opened it: the lock must be
    // on the file that the path names now
    struct stat held {
    }, named{};
    if (::fstat(fd, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
        held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) == 0) {
        [[maybe_unused]] const ssize_t w = ::pwrite(fd, pid.data(), pid.size(), 0);
      }
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw FileError(path_.string(), "cannot lock: the lock file keeps being replaced");
}

bool FileLock::isHeld(const fs::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;  // a holder that ended removed it
  // a shared lock is refused while a holder has its exclusive one (also over NFS, where
  // Linux maps flock to byte-range locks); taken, it is released at once by close
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return held;
}

FileLock::FileLock(FileLock&& other) noexcept : path_(std::move(other.path_)), fd_(other.fd_) {
  other.fd_ = -1;
}

FileLock::~FileLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still held, so that nobody locks the old file after us
  ::close(fd_);
}

// ---------------------------------------------------------------------------------------
// OutputDirectory

namespace {

constexpr const char* kStagingMarker = ".clbench-staging";

bool isPrefixOf(const fs::path& ancestor, const fs::path& path) {
  auto a = ancestor.begin();
  auto p = path.begin();
  for (; a != ancestor.end(); ++a, ++p) {
    if (p == path.end() || *a != *p) return false;
  }
  return true;
}

/// Staging folders of `target` that a dead writer left (they carry the marker).
void removeStaleStaging(const fs::path& target) {
  std::error_code ec;
  const std::string prefix = target.filename().string() + ".partial.";
  for (const auto& entry : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !entry.is_directory(ec)) continue;
    if (fs::is_regular_file(entry.path() / kStagingMarker, ec)) fs::remove_all(entry.path(), ec);
  }
}

}  // namespace

OutputDirectory::OutputDirectory(const fs::path& target, std::string what, Recognizer replaceable,
                                 bool force)
    : target_(normalizedOutputPath(target)), what_(std::move(what)), parents_(target_) {
  const std::string name = target_.string();
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec).lexically_normal();
  if (!target_.has_relative_path()) throw FileError(name, "the root folder cannot be a " + what_);
  if (!ec && isPrefixOf(target_, cwd)) {
    throw FileError(
        name, "is the working directory or one of its parents; name a new folder for the " + what_);
  }
  const fs::file_status status = fs::symlink_status(target_, ec);
  if (fs::exists(status)) {
    if (fs::is_symlink(status))
      throw FileError(name, "is a symbolic link; name the " + what_ + " itself");
    if (!fs::is_directory(status))
      throw FileError(name, "exists and is not a directory; it is not replaced");
  }
  try {
    parents_.create();  // removed again if the command fails
    if (!fs::is_directory(target_.parent_path(), ec)) {
      throw FileError(target_.parent_path().string(), "is not a directory");
    }
    lock_.emplace_back(fs::path(name + ".lock"), name);
    if (fs::is_directory(target_, ec) && !fs::is_empty(target_, ec) && !force &&
        !(replaceable && replaceable(target_))) {
      throw FileError(name, "is a non-empty directory that is not a " + what_ +
                                " clbench wrote; it is not replaced (name a new folder, or pass "
                                "--force to replace it as a whole)");
    }
    removeStaleStaging(target_);
    staging_ = fs::path(name + ".partial." + std::to_string(::getpid()));
    fs::remove_all(staging_, ec);
    if (!fs::create_directory(staging_, ec)) {
      throw FileError(staging_.string(), "cannot create the " + what_ + "'s staging folder: " +
                                             (ec ? ec.message() : std::string("it exists")));
    }
    writeFileAtomic(staging_ / kStagingMarker, "");
  } catch (...) {
    cleanUp();
    throw;
  }
}

OutputDirectory::~OutputDirectory() {
  if (!committed_) cleanUp();
}

void OutputDirectory::cleanUp() noexcept {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  lock_.clear();  // the parents, when empty, go with parents_
}

void OutputDirectory::commit() {
  CLB_CHECK(!committed_, "OutputDirectory committed twice");
  std::error_code ec;
  fs::remove(staging_ / kStagingMarker, ec);
  if (fs::is_directory(fs::symlink_status(target_, ec))) {
    // exchange the two in one step, so that the target is always a whole output
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      if (errno != EINVAL && errno != ENOSYS) {
        throw FileError(target_.string(), std::string("cannot move the finished ") + what_ +
                                              " into place: " + std::strerror(errno));
      }
      // a file system without the exchange: move the old one aside first
      const fs::path old = target_.string() + ".old." + std::to_string(::getpid());
      fs::rename(target_, old, ec);
      if (ec)
        throw FileError(target_.string(),
                        "cannot move the earlier " + what_ + " aside: " + ec.message());
      fs::rename(staging_, target_, ec);
      if (ec)
        throw FileError(target_.string(),
                        "cannot move the finished " + what_ + " into place: " + ec.message());
      fs::remove_all(old, ec);
    } else {
      fs::remove_all(staging_, ec);  // now the earlier output
    }
  } else {
    fs::rename(staging_, target_, ec);
    if (ec)
      throw FileError(target_.string(),
                      "cannot move the finished " + what_ + " into place: " + ec.message());
  }
  committed_ = true;
  staging_.clear();
  lock_.clear();
  parents_.keep();
}

}  // namespace clb
