#pragma once
/// The PNG encodings synth can write (`synth --png-compression`), apart from
/// the writer pool so that synthesizer.hpp needs no OpenCV header.
namespace lct::synth {

/// How a PNG's deflate stream is made. Both are lossless (the same pixels
/// decode back); they differ in CPU and bytes (BENCHMARKS.md, "Per core, and
/// the PNG options").
enum class PngEncoding {
  kDefault,     ///< OpenCV's default: zlib level 1, SUB filter, Z_RLE
  kHuffmanOnly  ///< the same with Z_HUFFMAN_ONLY (no LZ matching): cheaper on noisy images
};

}  // namespace lct::synth
