#pragma once
/// \file errors.hpp
/// Input errors at the I/O boundary. Every message names the file and the problem.

#include <sys/stat.h>

#include <cerrno>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace strux::io {

/// "WIDTHxHEIGHT", the image size as error messages print it.
inline std::string SizeText(int64_t w, int64_t h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

/// Bad input: a file that is missing, unreadable, corrupt, of the wrong type or size.
class InputError : public std::runtime_error {
 public:
  InputError(std::string path, std::string problem)
      : std::runtime_error(path + ": " + problem),
        path_(std::move(path)),
        problem_(std::move(problem)) {}
  const std::string& path() const { return path_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

/// One frame of a sequence is bad; the caller may warn and skip it.
class BadFrameError : public InputError {
 public:
  using InputError::InputError;
};

/// The dataset as a whole cannot be read (no such folder, no frames, bad index files).
class BadDatasetError : public InputError {
 public:
  using InputError::InputError;
};

/// Why `path` cannot be read as a regular file, or std::nullopt when it can be opened as one
/// (symlinks followed). Checked with stat() before any open: opening a FIFO blocks until a
/// writer appears and a device can stream forever, so those are refused without being opened.
inline std::optional<std::string> NotARegularFile(const std::string& path) {
  struct stat st {};
  if (path.empty()) return std::string("empty file name");
  if (::stat(path.c_str(), &st) != 0) {
    switch (errno) {
      case ENOENT:
        return std::string("file not found");
      case ENOTDIR:
        return std::string("file not found (a component of the path is not a folder)");
      case ELOOP:
        return std::string("symlink loop (too many levels of symbolic links)");
      case EACCES:
        return std::string("permission denied");
      case ENAMETOOLONG:
        return std::string("file name too long");
      default:
        return std::string("cannot stat file (errno ") + std::to_string(errno) + ")";
    }
  }
  if (S_ISREG(st.st_mode)) return std::nullopt;
  if (S_ISDIR(st.st_mode)) return std::string("is a folder, expected a regular file");
  if (S_ISFIFO(st.st_mode)) return std::string("not a regular file (a FIFO / named pipe)");
  if (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode))
    return std::string("not a regular file (a device)");
  if (S_ISSOCK(st.st_mode)) return std::string("not a regular file (a socket)");
  return std::string("not a regular file");
}

/// Throws `Error` (an InputError type) naming `path` unless it is a regular file (NotARegularFile).
template <class Error = InputError>
void RequireRegularFile(const std::string& path) {
  if (auto problem = NotARegularFile(path)) throw Error(path, *problem);
}

}  // namespace strux::io
