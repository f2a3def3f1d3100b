#include "core/file_tree.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace mdqn::core {

namespace {
[[noreturn]] void fail(const char* what, const std::string& path, int err) {
  throw std::runtime_error(std::string(what) + " " + path + ": " + std::strerror(err));
}
// Reads errno before anything else can change it (the arguments allocate nothing).
[[noreturn]] void fail_errno(const char* what, const std::string& path) { fail(what, path, errno); }

// Closes the folder (and the descriptor it was opened from) on every way out, throws included.
using DirHandle = std::unique_ptr<DIR, int (*)(DIR*)>;

// The entry names of an open folder, without "." and "..", in readdir order.
std::vector<std::string> entry_names(DIR* dir, const std::string& path) {
  std::vector<std::string> names;
  errno = 0;
  while (const dirent* e = ::readdir(dir)) {
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.emplace_back(e->d_name);
  }
  if (errno != 0) fail_errno("cannot read folder", path);
  return names;
}

// Removes the entries of the open folder `dir_fd` (named `path` in messages) depth first, through
// *at() calls relative to the folder's descriptor, so a deep tree never builds long path strings
// and a folder renamed meanwhile is not escaped. Takes ownership of dir_fd.
void remove_contents(int dir_fd, const std::string& path) {
  DirHandle dir(::fdopendir(dir_fd), ::closedir);
  if (!dir) {
    const int err = errno;
    ::close(dir_fd);
    fail("cannot read folder", path, err);
  }
  // Entries are removed after the listing: unlinking while readdir walks may skip entries.
  const std::vector<std::string> names = entry_names(dir.get(), path);
  const int fd = ::dirfd(dir.get());
  for (const std::string& name : names) {
    const std::string child = path + "/" + name;
    struct stat st {};
    if (::fstatat(fd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
      if (errno == ENOENT) continue;
      fail_errno("cannot stat", child);
    }
    if (S_ISDIR(st.st_mode)) {
      const int child_fd = ::openat(fd, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
      if (child_fd < 0) fail_errno("cannot open folder", child);
      remove_contents(child_fd, child);
    }
    if (::unlinkat(fd, name.c_str(), S_ISDIR(st.st_mode) ? AT_REMOVEDIR : 0) != 0 && errno != ENOENT) {
      fail_errno("cannot remove", child);
    }
  }
}
}  // namespace

void remove_tree(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    fail_errno("cannot stat", path);
  }
  if (S_ISDIR(st.st_mode)) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) fail_errno("cannot open folder", path);
    remove_contents(fd, path);
    if (::rmdir(path.c_str()) != 0 && errno != ENOENT) fail_errno("cannot remove", path);
  } else if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    fail_errno("cannot remove", path);
  }
}

std::vector<std::string> list_directory(const std::string& path) {
  DirHandle dir(::opendir(path.c_str()), ::closedir);
  if (!dir) fail_errno("cannot read folder", path);
  std::vector<std::string> names = entry_names(dir.get(), path);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace mdqn::core
