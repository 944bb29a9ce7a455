#pragma once
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace lct::test {

inline std::filesystem::path source_dir() { return LCTRACK_SOURCE_DIR; }
inline std::filesystem::path scenario_path(const std::string& name) {
  return source_dir() / "scenarios" / name / "scenario.json";
}

/// A fresh scratch folder under LCTRACK_TEST_TMP.
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(LCTRACK_TEST_TMP) / ("scenarios_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace lct::test
