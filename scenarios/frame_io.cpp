#include "scenarios/frame_io.hpp"

#include <algorithm>
#include <cstdint>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"

namespace lct {
namespace fs = std::filesystem;

namespace {

std::uint32_t big_endian_u32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

std::string size_text(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

/// The fields of a PNG's IHDR chunk.
struct PngHeader {
  int width = 0;
  int height = 0;
};

/// What is wrong with the signature and IHDR of a PNG file's bytes (empty:
/// nothing, and `header` is filled): no PNG, or a side outside
/// 1..limits::kMaxImageSide.
std::string header_problem(const std::uint8_t* bytes, std::size_t size, PngHeader* header) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  // Signature (8), IHDR length (4) = 13, "IHDR" (4), its 13 bytes, CRC (4).
  constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 13 + 4;
  if (size < 8 || !std::equal(kSignature, kSignature + 8, bytes)) return "no PNG signature (" + std::to_string(size) + " bytes)";
  if (size < kHeaderBytes) return "truncated PNG header (" + std::to_string(size) + " bytes)";
  if (big_endian_u32(bytes + 8) != 13 || std::memcmp(bytes + 12, "IHDR", 4) != 0)
    return "the PNG does not start with its 13-byte IHDR chunk";
  const std::uint32_t width = big_endian_u32(bytes + 16), height = big_endian_u32(bytes + 20);
  if (width < 1 || height < 1 || width > limits::kMaxImageSide || height > limits::kMaxImageSide) {
    return "its header claims " + std::to_string(width) + "x" + std::to_string(height) + " pixels (1.." +
           std::to_string(limits::kMaxImageSide) + " per side at most)";
  }
  header->width = static_cast<int>(width);
  header->height = static_cast<int>(height);
  return {};
}

/// The file's bytes, its header checked, and the header; `what` names the
/// kind of image in the messages ("image", "depth image").
struct CheckedPng {
  std::string bytes;
  PngHeader header;
};

/// The bytes of a frame file: a regular file (or a link to one) of at most
/// limits::kMaxImageFileBytes, read in one pass that stops past the limit
/// (a link to /dev/zero, a FIFO or a file that grows is never read whole).
std::string read_frame_bytes(const fs::path& file) {
  return read_file_bounded(file, static_cast<std::uintmax_t>(limits::kMaxImageFileBytes), [&](const FileRefusal& r) {
    switch (r.kind) {
      case FileRefusal::kNotRegular: throw InputError(file.string() + ": not a regular file (expected a PNG file)");
      case FileRefusal::kTooLarge:
        throw InputError(file.string() + ": " + std::to_string(r.size) + " bytes, more than any frame (expected a PNG of " +
                         std::to_string(limits::kMaxImageFileBytes >> 20) + " MiB at most)");
      case FileRefusal::kMissing:
      case FileRefusal::kCannotOpen: break;
    }
    throw InputError(file.string() + ": cannot open the file for reading (expected a readable file)");
  });
}

CheckedPng read_checked_png(const fs::path& file, const char* what, const char* expected) {
  CheckedPng png;
  png.bytes = read_frame_bytes(file);
  const std::string problem =
      header_problem(reinterpret_cast<const std::uint8_t*>(png.bytes.data()), png.bytes.size(), &png.header);
  if (!problem.empty())
    throw InputError(file.string() + ": unreadable " + what + ": " + problem + " (expected " + expected + ")");
  return png;
}

cv::Mat decode(const fs::path& file, const CheckedPng& png, const char* what, const char* expected) {
  const cv::Mat buffer(1, static_cast<int>(png.bytes.size()), CV_8UC1, const_cast<char*>(png.bytes.data()));
  cv::Mat img = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
  if (img.empty()) throw InputError(file.string() + ": unreadable " + what + " (expected " + expected + ")");
  return img;
}

}  // namespace

cv::Mat read_colour_frame(const fs::path& file, cv::Size expected) {
  constexpr const char* kExpected = "an 8-bit PNG";
  const CheckedPng png = read_checked_png(file, "image", kExpected);
  const PngHeader& h = png.header;
  if (expected.empty()) {
    if (h.width < limits::kMinImageSide || h.height < limits::kMinImageSide) {
      throw InputError(file.string() + ": " + size_text(h.width, h.height) + " pixels (expected at least " +
                       std::to_string(limits::kMinImageSide) + " per side)");
    }
  } else if (h.width != expected.width || h.height != expected.height) {
    throw InputError(file.string() + ": image size " + size_text(h.width, h.height) + " differs from the calibration's " +
                     size_text(expected.width, expected.height));
  }
  // The contract: 8-bit colour, or 8-bit grey (converted). 16-bit frames
  // are scaled to 8 bits, as IMREAD_COLOR does (depth has its own depthN/
  // folders); an alpha channel is an error.
  cv::Mat img = decode(file, png, "image", kExpected);
  if (img.channels() != 1 && img.channels() != 3) {
    throw InputError(file.string() + ": expected an 8-bit colour or grey PNG, got " + std::to_string(img.channels()) +
                     " channels (an alpha channel is not part of the contract)");
  }
  if (img.depth() == CV_16U) img.convertTo(img, CV_8U, 1.0 / 256.0);
  if (img.depth() != CV_8U) throw InputError(file.string() + ": expected an 8-bit colour or grey PNG");
  if (img.channels() == 1) cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
  // The decoder's size is the header's; checked again, as the rest relies on it.
  if (img.size() != cv::Size(h.width, h.height))
    throw InputError(file.string() + ": decoded " + size_text(img.cols, img.rows) + " pixels, its header says " +
                     size_text(h.width, h.height));
  return img;
}

namespace {

/// What a single-channel frame kind is: its name in messages, its OpenCV
/// type and what the message says was expected.
struct SingleChannelKind {
  const char* what;       ///< "depth image"
  int type;               ///< CV_16UC1
  const char* expected;   ///< "a 16-bit grey PNG"
  const char* got_what;   ///< "a 16-bit single-channel depth PNG"
};

cv::Mat read_single_channel_frame(const fs::path& file, cv::Size expected, const SingleChannelKind& kind,
                                  const std::string& size_note) {
  const CheckedPng png = read_checked_png(file, kind.what, kind.expected);
  const PngHeader& h = png.header;
  if (h.width != expected.width || h.height != expected.height) {
    throw InputError(file.string() + ": " + kind.what + " size " + size_text(h.width, h.height) +
                     " differs from the calibration's " + size_text(expected.width, expected.height) + size_note);
  }
  cv::Mat img = decode(file, png, kind.what, kind.expected);
  if (img.type() != kind.type) {
    throw InputError(file.string() + ": expected " + kind.got_what + ", got " + std::to_string(img.channels()) +
                     " channel(s) of " + (img.depth() == CV_8U ? "8" : img.depth() == CV_16U ? "16" : "other") +
                     " bits");
  }
  if (img.size() != expected)
    throw InputError(file.string() + ": decoded " + size_text(img.cols, img.rows) + " pixels, its header says " +
                     size_text(h.width, h.height));
  return img;
}

}  // namespace

cv::Mat read_depth_frame(const fs::path& file, cv::Size expected, const std::string& size_source) {
  static constexpr SingleChannelKind kDepth{"depth image", CV_16UC1, "a 16-bit grey PNG", "a 16-bit single-channel depth PNG"};
  return read_single_channel_frame(file, expected, kDepth, " (" + size_source + ")");
}

cv::Mat read_label_frame(const fs::path& file, cv::Size expected) {
  static constexpr SingleChannelKind kLabel{"label image", CV_8UC1, "an 8-bit grey label PNG", "an 8-bit single-channel label PNG"};
  return read_single_channel_frame(file, expected, kLabel, "");
}

}  // namespace lct
