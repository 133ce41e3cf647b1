#pragma once
/// \file errors.hpp
/// Input errors at the I/O boundary. Every message names the file and the problem.

#include <stdexcept>
#include <string>
#include <utility>

namespace strux::io {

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

}  // namespace strux::io
