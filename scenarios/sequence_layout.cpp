#include "scenarios/sequence_layout.hpp"

#include <algorithm>
#include <charconv>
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

std::optional<int> parse_frame_file_name(const std::string& name) {
  const std::string ext = ".png";
  if (name.size() <= ext.size() || name.compare(name.size() - ext.size(), ext.size(), ext) != 0) return std::nullopt;
  const char* first = name.data();
  const char* last = name.data() + name.size() - ext.size();
  if (*first < '0' || *first > '9') return std::nullopt;  // from_chars would take a sign
  int frame = 0;
  const auto [end, ec] = std::from_chars(first, last, frame);
  if (ec != std::errc() || end != last) return std::nullopt;
  return frame;
}

}  // namespace lct
