#include "asymtre/experiments/durable_write.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <tuple>
#include <utility>
#include <vector>

namespace asymtre::experiments {

namespace fs = std::filesystem;

namespace {

std::string message(const std::string& what, const fs::path& path, int error, const std::string& doing = "") {
  return (what.empty() ? "" : what + ": ") + path.string() + ": " + (doing.empty() ? "" : doing + ": ") + std::strerror(error);
}

[[noreturn]] void fail(const std::string& what, const fs::path& path, int error, const std::string& doing = "") {
  throw WriteError(message(what, path, error, doing));
}

// Writes all of `text` to fd; 0 or the errno of the failure (a short write with no errno is a
// full device: ENOSPC).
int write_all(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return ENOSPC;
    text.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

// Where the bytes go: a symbolic link is followed; an existing non-regular file (a device, a
// FIFO) is written in place.
struct Target {
  fs::path path;
  bool in_place = false;
};

Target resolve(const fs::path& path) {
  Target t{path, false};
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(path, ec))) {
    const fs::path real = fs::weakly_canonical(path, ec);
    if (!ec) t.path = real;
  }
  const fs::file_status st = fs::status(t.path, ec);
  t.in_place = !ec && fs::exists(st) && !fs::is_regular_file(st);
  return t;
}

// A new temporary file beside `target` (same directory, so rename is atomic): ".NAME.tmp-PID-N".
std::pair<int, fs::path> open_temp(const fs::path& target, const std::string& what) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path temp = dir / ("." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return {fd, temp};
    if (errno != EEXIST) fail(what, target, errno, "cannot create a temporary file in " + dir.string());
  }
  fail(what, target, EEXIST, "cannot create a temporary file");
}

// fsync where the file system supports it (EINVAL: a device or FIFO that cannot sync).
int sync_fd(int fd) {
  if (::fsync(fd) == 0 || errno == EINVAL || errno == EROFS) return 0;
  return errno;
}

void sync_dir(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);  // the rename's durability across a power loss; not needed for correctness
  ::close(fd);
}

// Flushes, syncs, closes `fd` and renames `temp` over `target`; removes `temp` on failure.
void finish(int fd, int error, const fs::path& temp, const fs::path& target, bool in_place, const std::string& what) {
  if (!error) error = sync_fd(fd);
  if (::close(fd) != 0 && !error) error = errno;
  if (!in_place) {
    if (!error && ::rename(temp.c_str(), target.c_str()) != 0) error = errno;
    if (error) ::unlink(temp.c_str());
  }
  if (error) fail(what, target, error);
  if (!in_place) sync_dir(target);
}

}  // namespace

void write_file_durably(const fs::path& path, std::string_view text, const std::string& what) {
  const Target t = resolve(path);
  int fd = -1;
  fs::path temp;
  if (t.in_place) {
    fd = ::open(t.path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) fail(what, path, errno);
  } else {
    std::tie(fd, temp) = open_temp(t.path, what);
  }
  finish(fd, write_all(fd, text), temp, t.path, t.in_place, what);
}

DurableFile::DurableFile(fs::path path, std::string what) : what_(std::move(what)) {
  const Target t = resolve(path);
  target_ = t.path;
  in_place_ = t.in_place;
  if (in_place_) {
    fd_ = ::open(target_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd_ < 0) fail(what_, path, errno);
  } else {
    std::tie(fd_, temp_) = open_temp(target_, what_);
  }
}

DurableFile::~DurableFile() {
  if (fd_ < 0) return;
  ::close(fd_);
  if (!in_place_) ::unlink(temp_.c_str());
}

void DurableFile::flush_buffer() {
  if (!error_ && !buffer_.empty()) error_ = write_all(fd_, buffer_);
  buffer_.clear();
}

void DurableFile::write(std::string_view text) {
  if (fd_ < 0 || error_) return;
  buffer_.append(text);
  if (buffer_.size() >= (1u << 16)) flush_buffer();
}

void DurableFile::commit() {
  if (fd_ < 0) throw std::logic_error("DurableFile::commit: already committed");
  flush_buffer();
  const int fd = fd_;
  fd_ = -1;
  finish(fd, error_, temp_, target_, in_place_, what_);
}

AppendFile::AppendFile(fs::path path, std::string what) : path_(std::move(path)), what_(std::move(what)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(what_, path_, errno, "cannot open for appending");
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append(std::string_view line) {
  if (fd_ < 0) throw std::logic_error("AppendFile::append: closed");
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  if (const int error = write_all(fd_, line); error) {
    if (before >= 0) (void)::ftruncate(fd_, before);  // no torn row left behind
    fail(what_, path_, error);
  }
}

void AppendFile::close() {
  if (fd_ < 0) return;
  int error = sync_fd(fd_);
  if (::close(fd_) != 0 && !error) error = errno;
  fd_ = -1;
  if (error) fail(what_, path_, error);
}

DirLock::DirLock(const fs::path& dir, const std::string& what) {
  const fs::path file = dir / kFileName;
  fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(what, file, errno, "cannot open the lock file");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char buf[32] = {0};
    const ssize_t n = ::pread(fd_, buf, sizeof buf - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK) fail(what, file, error, "cannot lock");
    std::string pid = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    throw core::InputError((what.empty() ? "" : what + ": ") + dir.string() + " is being written by another run (pid " +
                           (pid.empty() ? std::string("unknown") : pid) + ", lock " + file.string() +
                           "); wait for it to finish or use another directory");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int error = errno ? errno : ENOSPC;
    ::close(fd_);
    fd_ = -1;
    fail(what, file, error);
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock; the file stays (removing it would race a waiting locker)
}

std::uint64_t free_bytes(const fs::path& dir) {
  struct statvfs s {};
  if (::statvfs(dir.c_str(), &s) != 0) return UINT64_MAX;
  return static_cast<std::uint64_t>(s.f_bavail) * static_cast<std::uint64_t>(s.f_frsize);
}

class CheckedStdout::Buffer : public std::streambuf {
 public:
  Buffer() : data_(1u << 16), tty_(::isatty(STDOUT_FILENO) == 1) { setp(data_.data(), data_.data() + data_.size()); }
  int error() const { return error_; }

 protected:
  // A terminal gets each line as it is printed (as C stdio's line buffering would).
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    const std::streamsize done = std::streambuf::xsputn(s, n);
    if (tty_ && n > 0 && std::memchr(s, '\n', static_cast<std::size_t>(n))) (void)drain();
    return done;
  }
  int_type overflow(int_type c) override {
    if (drain() != 0) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain(); }

 private:
  // Writes what is buffered; after a failure nothing more is written (the output is lost).
  int drain() {
    const std::string_view pending(pbase(), static_cast<std::size_t>(pptr() - pbase()));
    if (!error_ && !pending.empty()) error_ = write_all(STDOUT_FILENO, pending);
    setp(data_.data(), data_.data() + data_.size());
    return error_ ? -1 : 0;
  }
  std::vector<char> data_;
  bool tty_ = false;
  int error_ = 0;
};

CheckedStdout::CheckedStdout() : buffer_(std::make_unique<Buffer>()) {
  std::cout.flush();
  std::fflush(stdout);
  previous_ = std::cout.rdbuf(buffer_.get());
}

CheckedStdout::~CheckedStdout() {
  std::cout.flush();
  std::cout.rdbuf(previous_);
}

std::string CheckedStdout::finish() {
  std::cout.flush();
  int error = buffer_->error();
  if (!error && std::fflush(stdout) != 0) error = errno;  // anything written through C stdio
  if (!error && std::ferror(stdout)) error = EIO;
  return error ? std::strerror(error) : std::string();
}

}  // namespace asymtre::experiments
