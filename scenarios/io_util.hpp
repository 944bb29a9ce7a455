#pragma once
/// Small file helpers shared by the writers of scenarios/: every writer puts
/// its bytes under a temporary name in the destination folder and renames it
/// over the final name, so no reader ever sees a half-written file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

namespace lct {

/// A temporary name beside `path` (same folder, so the rename is atomic):
/// PATH.tmp.PID.N, N counting this process's temporaries.
std::filesystem::path temporary_path_for(const std::filesystem::path& path);

/// What temporary_path_for's name `filename` (a file name, no folder) is of.
struct TemporaryName {
  std::string final_name;  ///< the file it becomes
  long pid = 0;            ///< the process writing it
};
/// The parts of FINAL.tmp.PID.N, or nothing when `filename` is not of that
/// form (PID a positive pid_t, N a decimal counter).
std::optional<TemporaryName> parse_temporary_name(const std::string& filename);

/// Renames `tmp` over `path`; removes `tmp` and throws std::runtime_error
/// naming both on failure.
void commit_temporary(const std::filesystem::path& tmp, const std::filesystem::path& path);

/// Writes `size` bytes to `path` through a temporary file beside it and a
/// rename; the folder must exist. Throws std::runtime_error naming the file
/// and the OS reason (e.g. "No space left on device") on failure; the
/// temporary file is removed and `path` is left as it was.
void write_bytes_atomic(const std::filesystem::path& path, const void* data, std::size_t size);

/// Writes `text` to `path` through a temporary file and a rename. Creates the
/// parent folder. Throws std::runtime_error naming the file on failure.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

/// Checks, before anything is written, that `dir` is a directory or can be
/// created as one: neither `dir` nor any of its existing ancestors is a file.
/// Throws InputError "<flag>: <path>: exists and is not a directory ..." otherwise.
void check_output_directory(const std::filesystem::path& dir, const std::string& flag);

/// Why read_file_bounded refused a file.
struct FileRefusal {
  enum Kind { kMissing, kNotRegular, kTooLarge, kCannotOpen } kind;
  std::uintmax_t size = 0;  ///< kTooLarge: the size found (or the bytes read when it grew past the limit)
};

/// Reads a regular file (a symbolic link is followed; a device, FIFO or
/// folder is refused) of at most `max_bytes`: checked on its size, then
/// again while reading, so a file that grows meanwhile stops at the limit.
/// A refused file calls `refuse`, which throws the caller's own InputError
/// (each reader names its file kind and limit); an OS read error throws
/// std::runtime_error naming the file and the reason.
std::string read_file_bounded(const std::filesystem::path& path, std::uintmax_t max_bytes,
                              const std::function<void(const FileRefusal&)>& refuse);

/// Reads a whole file. Throws InputError naming the file when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace lct
