#include "scenarios/io_util.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include <atomic>
#include <charconv>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/error.hpp"

namespace lct {

namespace {
constexpr const char* kTemporaryMarker = ".tmp.";
}  // namespace

std::filesystem::path temporary_path_for(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::filesystem::path tmp = path;
  tmp += kTemporaryMarker + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return tmp;
}

std::optional<TemporaryName> parse_temporary_name(const std::string& filename) {
  const std::string marker = kTemporaryMarker;
  const std::size_t at = filename.rfind(marker);
  if (at == std::string::npos || at == 0) return std::nullopt;
  const char* first = filename.data() + at + marker.size();
  const char* last = filename.data() + filename.size();
  TemporaryName out;
  const auto [dot, ec] = std::from_chars(first, last, out.pid);
  // A pid is positive and fits pid_t: kill() of -1 or 0 (what a wider
  // value would wrap to) would find some process alive.
  if (ec != std::errc() || dot == first || out.pid <= 0 || out.pid > std::numeric_limits<pid_t>::max() || dot == last ||
      *dot != '.')
    return std::nullopt;
  unsigned long n = 0;
  const auto [end, ec2] = std::from_chars(dot + 1, last, n);
  if (ec2 != std::errc() || end == dot + 1 || end != last) return std::nullopt;
  out.final_name = filename.substr(0, at);
  return out;
}

void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    // The rename's error is the one reported: the removal gets its own code.
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  }
}

namespace {

/// "cannot <what> <path> (temporary <tmp>): <the OS reason>" for errno `err`.
std::runtime_error os_error(const std::string& what, const std::filesystem::path& path, const std::filesystem::path& tmp,
                            int err) {
  return std::runtime_error("cannot " + what + " " + path.string() + " (temporary " + tmp.filename().string() +
                            "): " + std::system_category().message(err));
}

/// Writes all of [data, data + size) to the open descriptor fd; errno on failure.
bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ::ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

void write_bytes_atomic(const std::filesystem::path& path, const void* data, std::size_t size) {
  const std::filesystem::path tmp = temporary_path_for(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw os_error("open", path, tmp, errno);
  // write, then close: either can report a full disk (ENOSPC) or a quota
  // (EDQUOT); the OS reason is kept and the temporary file removed.
  const bool written = write_all(fd, static_cast<const char*>(data), size);
  const int write_errno = errno;
  const bool closed = ::close(fd) == 0;
  const int close_errno = errno;
  if (!written || !closed) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw os_error("write", path, tmp, !written ? write_errno : close_errno);
  }
  commit_temporary(tmp, path);
}

void write_text_atomic(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  write_bytes_atomic(path, text.data(), text.size());
}

void check_output_directory(const std::filesystem::path& dir, const std::string& flag) {
  for (std::filesystem::path p = dir; !p.empty(); p = p.parent_path()) {
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(p, ec);
    if (std::filesystem::is_directory(st)) return;
    if (std::filesystem::exists(st)) {
      throw InputError(flag + ": " + p.string() + ": exists and is not a directory (expected a directory" +
                       (p == dir ? std::string() : " to create " + dir.string() + " in") + ")");
    }
    if (p == p.parent_path()) return;
  }
}

std::string read_file_bounded(const std::filesystem::path& path, std::uintmax_t max_bytes,
                              const std::function<void(const FileRefusal&)>& refuse) {
  const auto refused = [&](FileRefusal::Kind kind, std::uintmax_t size) {
    refuse(FileRefusal{kind, size});
    throw std::logic_error("read_file_bounded: the refusal of " + path.string() + " did not throw");
  };
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (status.type() == std::filesystem::file_type::not_found) refused(FileRefusal::kMissing, 0);
  if (ec || !std::filesystem::exists(status)) refused(FileRefusal::kCannotOpen, 0);  // e.g. a folder it may not search
  if (!std::filesystem::is_regular_file(status)) refused(FileRefusal::kNotRegular, 0);
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > max_bytes) refused(FileRefusal::kTooLarge, size);
  std::ifstream in(path, std::ios::binary);
  if (!in) refused(FileRefusal::kCannotOpen, 0);
  std::string bytes;
  if (!ec) bytes.reserve(static_cast<std::size_t>(size));
  char chunk[1 << 16];
  while (in.read(chunk, sizeof(chunk)) || in.gcount() > 0) {
    bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > max_bytes) refused(FileRefusal::kTooLarge, bytes.size());
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path.string() + ": " + std::system_category().message(errno));
  return bytes;
}

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path.string() + ": is a directory (expected a readable file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open the file for reading (expected a readable file)");
  std::ostringstream os;
  os << in.rdbuf();
  if (in.bad()) throw std::runtime_error("cannot read " + path.string() + ": " + std::system_category().message(errno));
  return os.str();
}

}  // namespace lct
