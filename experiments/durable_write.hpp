// Durable output: every file a command writes goes to a temporary file in the
// target's directory, is flushed, fsync'ed and checked, then renamed over the target, so a
// reader finds the old file or the new one, never a torn one. A failed write is a WriteError — a
// core::InputError, the CLI's exit 2 — naming the file and the OS error
// ("--out: results/report.json: No space left on device"). One helper for every writer.
//
// A target that exists and is not a regular file (/dev/null, /dev/full, a FIFO) is written in
// place, checked the same way; a symbolic link is followed (the file it names is replaced).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <streambuf>
#include <string>
#include <string_view>

#include "asymtre/core/scenario_io.hpp"

namespace asymtre::experiments {

class WriteError : public core::InputError {
 public:
  using core::InputError::InputError;
};

// Writes `text` to `path` as above. `what` (a flag such as "--out", or "") starts the message.
void write_file_durably(const std::filesystem::path& path, std::string_view text, const std::string& what = "");

// A file written in pieces (message traces): buffered writes to the temporary file, renamed over
// the target by commit(). write() never throws (it is called from trace callbacks): the first
// error is kept, later writes are dropped, and commit() throws it. Destroyed uncommitted, the
// temporary is removed and the target left as it was.
class DurableFile {
 public:
  DurableFile(std::filesystem::path path, std::string what);  // throws WriteError
  DurableFile(const DurableFile&) = delete;
  DurableFile& operator=(const DurableFile&) = delete;
  ~DurableFile();
  void write(std::string_view text);
  void commit();  // flush, fsync, close, rename; throws WriteError

 private:
  void flush_buffer();
  std::filesystem::path target_, temp_;
  std::string what_, buffer_;
  int fd_ = -1;
  int error_ = 0;  // errno of the first failure
  bool in_place_ = false;
};

// An append-only file (an experiment's trials.jsonl): each append is one whole line written
// with write(2), so after kill -9 a row is in the file whole or not at all; a write that fails
// part-way is cut back off the file before append() throws WriteError. Not thread-safe (the
// runner serializes appends); close() fsyncs and checks.
class AppendFile {
 public:
  AppendFile(std::filesystem::path path, std::string what);  // throws WriteError
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  ~AppendFile();
  void append(std::string_view line);
  void close();
  bool is_open() const { return fd_ >= 0; }

 private:
  std::filesystem::path path_;
  std::string what_;
  int fd_ = -1;
};

// One writer per result directory: an exclusive flock(2) on DIR/.asymtre.lock, the holder's pid
// written in it, held until destruction (or the process's end, kill -9 included). A directory
// locked by another run (another process, or another lock in this one) is a core::InputError
// naming the holder's pid (exit 2).
class DirLock {
 public:
  static constexpr const char* kFileName = ".asymtre.lock";
  DirLock(const std::filesystem::path& dir, const std::string& what);
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  ~DirLock();

 private:
  int fd_ = -1;
};

// Bytes free for an unprivileged writer in `dir` (statvfs f_bavail x f_frsize); UINT64_MAX
// when the file system does not say.
std::uint64_t free_bytes(const std::filesystem::path& dir);

// stdout as the CLI writes it: while this object lives, std::cout writes to fd 1 through a
// buffer that calls write(2) itself and keeps the errno of the first failure (C stdio would
// lose it before exit). finish() flushes and says "" when everything reached stdout, else the
// OS error ("No space left on device"). main() holds one.
class CheckedStdout {
 public:
  CheckedStdout();
  CheckedStdout(const CheckedStdout&) = delete;
  CheckedStdout& operator=(const CheckedStdout&) = delete;
  ~CheckedStdout();
  std::string finish();

 private:
  class Buffer;
  std::unique_ptr<Buffer> buffer_;
  std::streambuf* previous_ = nullptr;
};

}  // namespace asymtre::experiments
