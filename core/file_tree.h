#pragma once
// Folder removal and listing on POSIX calls instead of std::filesystem's directory iterators.
//
// Why: the pip LibTorch (2.5 and later, 2.11.0 included) exports its own statically linked copy of
// libstdc++'s std::filesystem (pytorch/pytorch#133437). A binary linked against it resolves
// std::filesystem::remove_all and the directory iterators to torch's copy, whose internals differ
// from the libstdc++ the binary was compiled with; on a GPU machine `mdqn train` died with SIGSEGV
// (a call through address 0) in the first remove_all of a non-empty checkpoint folder. Functions
// without directory iteration (exists, is_directory, rename, create_directories) were not affected
// there and stay on std::filesystem.
#include <string>
#include <vector>

namespace mdqn::core {

/// Removes `path` and everything below it, like `rm -rf` without following symbolic links (a link is
/// removed, not its target). A missing path is not an error. Throws std::runtime_error naming the
/// entry that could not be removed and why.
void remove_tree(const std::string& path);

/// The names of the entries of folder `path` (without "." and ".."), sorted. Throws
/// std::runtime_error naming the folder if it cannot be read.
std::vector<std::string> list_directory(const std::string& path);

}  // namespace mdqn::core
