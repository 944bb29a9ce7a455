#pragma once
/// The frame files of a sequence as the tracker (and the BOP export) reads them (DESIGN.md
/// "Contract": PNG only). A file is read once into memory, its PNG
/// signature and IHDR header are checked (sides within limits, the
/// calibrated size) and only then is it decoded from those very bytes. So a
/// file that is no PNG never reaches OpenCV's other decoders, and a header
/// that claims 30000×30000 pixels is refused before the decoder allocates
/// gigabytes for it. Bad input throws lct::InputError naming the file.
#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace lct {

/// A colour frame, CV_8UC3 BGR: 8-bit colour as is, 8-bit grey converted,
/// 16-bit scaled to 8 bits (as IMREAD_COLOR does); an alpha channel is an
/// error. `expected`: the calibrated size; empty = any size with sides in
/// limits::kMinImageSide..kMaxImageSide (a recording whose calibration
/// takes its size from the first frame).
cv::Mat read_colour_frame(const std::filesystem::path& file, cv::Size expected);

/// A depth frame, CV_16UC1 of exactly `expected` pixels; `size_source` says
/// where that size comes from, for the message.
cv::Mat read_depth_frame(const std::filesystem::path& file, cv::Size expected, const std::string& size_source);

/// A label frame (maskN/ of a synth sequence, docs/sequence.md), CV_8UC1 of
/// exactly `expected` pixels: an 8-bit single-channel PNG.
cv::Mat read_label_frame(const std::filesystem::path& file, cv::Size expected);

}  // namespace lct
