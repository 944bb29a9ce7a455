#include "scenarios/sequence_layout.hpp"

#include <algorithm>
#include <cstdio>

namespace lct {
namespace {

constexpr const char* kPrefixes[] = {"cam", "mask", "depth"};  // ImageKind's order

}  // namespace

std::string image_folder_name(ImageKind kind, int camera) {
  return kPrefixes[static_cast<int>(kind)] + std::to_string(camera);
}

bool is_image_folder_name(const std::string& name) {
  for (const char* prefix : kPrefixes) {
    const std::string p = prefix;
    if (name.size() > p.size() && name.compare(0, p.size(), p) == 0)
      return std::all_of(name.begin() + static_cast<long>(p.size()), name.end(), [](char c) { return c >= '0' && c <= '9'; });
  }
  return false;
}

std::string frame_file_name(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.png", frame);
  return buf;
}

}  // namespace lct
