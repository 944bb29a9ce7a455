#pragma once
/// Byte-level views of written files, for the synth tests that compare two
/// runs' outputs (shards against one run, depth on against off).
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace lct::test {

/// The whole file's bytes.
inline std::string bytes_of(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Every regular file below `dir`, relative path → bytes.
inline std::map<std::string, std::string> tree(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[std::filesystem::relative(e.path(), dir).string()] = bytes_of(e.path());
  return out;
}

}  // namespace lct::test
