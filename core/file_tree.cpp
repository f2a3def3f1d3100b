#include "core/file_tree.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace mdqn::core {

namespace {
[[noreturn]] void fail(const std::string& what, const std::string& path, int err) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(err));
}

// Removes the entries of the open folder `dir_fd` (named `path` in messages) depth first, through
// *at() calls relative to the folder's descriptor, so a deep tree never builds long path strings
// and a folder renamed meanwhile is not escaped.
void remove_contents(int dir_fd, const std::string& path) {
  DIR* dir = ::fdopendir(dir_fd);
  if (dir == nullptr) {
    const int err = errno;
    ::close(dir_fd);
    fail("cannot read folder", path, err);
  }
  std::vector<std::string> names;
  errno = 0;
  while (const dirent* e = ::readdir(dir)) {
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.emplace_back(e->d_name);
  }
  // Entries are removed after the listing: unlinking while readdir walks may skip entries.
  const int read_err = errno;
  if (read_err != 0) {
    ::closedir(dir);
    fail("cannot read folder", path, read_err);
  }
  const int fd = ::dirfd(dir);
  for (const std::string& name : names) {
    const std::string child = path + "/" + name;
    struct stat st {};
    if (::fstatat(fd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
      if (errno == ENOENT) continue;
      const int err = errno;
      ::closedir(dir);
      fail("cannot stat", child, err);
    }
    if (S_ISDIR(st.st_mode)) {
      const int child_fd = ::openat(fd, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
      if (child_fd < 0) {
        const int err = errno;
        ::closedir(dir);
        fail("cannot open folder", child, err);
      }
      try {
        remove_contents(child_fd, child);  // closes child_fd
      } catch (...) {
        ::closedir(dir);
        throw;
      }
    }
    if (::unlinkat(fd, name.c_str(), S_ISDIR(st.st_mode) ? AT_REMOVEDIR : 0) != 0 && errno != ENOENT) {
      const int err = errno;
      ::closedir(dir);
      fail("cannot remove", child, err);
    }
  }
  ::closedir(dir);  // also closes dir_fd
}
}  // namespace

void remove_tree(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    fail("cannot stat", path, errno);
  }
  if (S_ISDIR(st.st_mode)) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) fail("cannot open folder", path, errno);
    remove_contents(fd, path);
    if (::rmdir(path.c_str()) != 0 && errno != ENOENT) fail("cannot remove", path, errno);
  } else if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    fail("cannot remove", path, errno);
  }
}

std::vector<std::string> list_directory(const std::string& path) {
  DIR* dir = ::opendir(path.c_str());
  if (dir == nullptr) fail("cannot read folder", path, errno);
  std::vector<std::string> names;
  errno = 0;
  while (const dirent* e = ::readdir(dir)) {
    if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.emplace_back(e->d_name);
  }
  const int err = errno;
  ::closedir(dir);
  if (err != 0) fail("cannot read folder", path, err);
  std::sort(names.begin(), names.end());
  return names;
}

bool is_directory_path(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

}  // namespace mdqn::core
