#pragma once
/// The file layout of a sequence directory (docs/sequence.md): the one
/// spelling of its image folders and frame files, for the writer (synth)
/// and the readers (track, eval, export-bop, the manifest check).
///   camN/NNNNNN.png    colour of camera N
///   maskN/NNNNNN.png   labels (link id + 1 per pixel, 0 background)
///   depthN/NNNNNN.png  uint16 depth (× depth_scale_mm_N = camera Z in mm)
#include <optional>
#include <string>

namespace lct {

enum class ImageKind { kColour, kMask, kDepth };

/// "cam0", "mask1", "depth0", ... (camera ≥ 0).
std::string image_folder_name(ImageKind kind, int camera);

/// True for camN, maskN and depthN, N one or more decimal digits.
bool is_image_folder_name(const std::string& name);

/// "000042.png": frame `frame` (≥ 0) in any image folder.
std::string frame_file_name(int frame);

/// The frame of a frame file's name: decimal digits and ".png" (what
/// frame_file_name writes, or any other digit count), as an int ≥ 0;
/// nothing for any other name.
std::optional<int> parse_frame_file_name(const std::string& name);

}  // namespace lct
