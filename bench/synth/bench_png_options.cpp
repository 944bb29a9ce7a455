/// bench_png_options SEQUENCE [RUNS] [MAX_IMAGES]: for each image kind of a
/// synthesised sequence (cam0/ colour, mask0/ labels, depth0/ when present)
/// decodes up to MAX_IMAGES (default 40) frames once, then encodes all of
/// them with every PNG setting below RUNS times (default 5), single-threaded,
/// and prints per setting and kind the median over runs of the encode time
/// per image (ms of this thread's CPU, and wall) and the bytes per image.
/// Every encoding is decoded again and must give the original pixels
/// (exit 1 otherwise). BENCHMARKS.md quotes it.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#ifdef LCTRACK_BENCH_SPNG
#include <spng.h>
#include <zlib.h>
#endif
#ifdef LCTRACK_BENCH_LIBDEFLATE
#include <libdeflate.h>
#endif

namespace fs = std::filesystem;

namespace {

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Setting {
  const char* name;
  std::vector<int> params;
  /// Another encoder (empty: cv::imencode with params).
  bool (*encode)(const cv::Mat&, std::vector<unsigned char>&) = nullptr;
};

/// The rows as PNG stores them: RGB (OpenCV holds BGR), 16-bit samples
/// big-endian when swap16 (libspng takes them in host order).
cv::Mat png_order(const cv::Mat& im, bool swap16) {
  cv::Mat out;
  if (im.channels() == 3) {
    cv::cvtColor(im, out, cv::COLOR_BGR2RGB);
  } else {
    out = im.clone();
  }
  if (swap16 && out.depth() == CV_16U) {
    for (int r = 0; r < out.rows; ++r) {
      auto* p = out.ptr<unsigned short>(r);
      for (int c = 0; c < out.cols * out.channels(); ++c) p[c] = static_cast<unsigned short>((p[c] >> 8) | (p[c] << 8));
    }
  }
  return out;
}

#ifdef LCTRACK_BENCH_SPNG
/// libspng 0.7 with OpenCV's default settings: SUB filter, zlib level 1, Z_RLE.
bool encode_spng(const cv::Mat& im, std::vector<unsigned char>& bytes) {
  const cv::Mat rows = png_order(im, false);
  spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
  spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1);
  spng_ihdr ihdr{};
  ihdr.width = static_cast<std::uint32_t>(im.cols);
  ihdr.height = static_cast<std::uint32_t>(im.rows);
  ihdr.bit_depth = im.depth() == CV_16U ? 16 : 8;
  ihdr.color_type = im.channels() == 3 ? SPNG_COLOR_TYPE_TRUECOLOR : SPNG_COLOR_TYPE_GRAYSCALE;
  spng_set_ihdr(ctx, &ihdr);
  spng_set_option(ctx, SPNG_FILTER_CHOICE, SPNG_FILTER_CHOICE_SUB);
  spng_set_option(ctx, SPNG_IMG_COMPRESSION_LEVEL, 1);
  spng_set_option(ctx, SPNG_IMG_COMPRESSION_STRATEGY, Z_RLE);
  int err = spng_encode_image(ctx, rows.data, rows.total() * rows.elemSize(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
  std::size_t size = 0;
  void* buf = err ? nullptr : spng_get_png_buffer(ctx, &size, &err);
  if (buf) bytes.assign(static_cast<unsigned char*>(buf), static_cast<unsigned char*>(buf) + size);
  std::free(buf);
  spng_ctx_free(ctx);
  return err == 0;
}
#endif

#ifdef LCTRACK_BENCH_LIBDEFLATE
void put32(std::vector<unsigned char>& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<unsigned char>(v >> s));
}
void chunk(std::vector<unsigned char>& b, const char* type, const unsigned char* data, std::size_t n) {
  put32(b, static_cast<std::uint32_t>(n));
  const std::size_t at = b.size();
  b.insert(b.end(), type, type + 4);
  if (n > 0) b.insert(b.end(), data, data + n);
  put32(b, static_cast<std::uint32_t>(libdeflate_crc32(0, b.data() + at, n + 4)));
}
/// A minimal PNG writer: SUB filter on every row, the zlib stream from
/// libdeflate at `level`.
bool encode_libdeflate_level(const cv::Mat& im, std::vector<unsigned char>& bytes, int level) {
  const cv::Mat rows = png_order(im, true);
  const std::size_t bpp = rows.elemSize(), stride = rows.cols * bpp;
  std::vector<unsigned char> raw((stride + 1) * rows.rows);
  for (int r = 0; r < rows.rows; ++r) {
    const unsigned char* src = rows.ptr<unsigned char>(r);
    unsigned char* dst = raw.data() + r * (stride + 1);
    dst[0] = 1;  // SUB
    for (std::size_t i = 0; i < stride; ++i) dst[1 + i] = static_cast<unsigned char>(src[i] - (i >= bpp ? src[i - bpp] : 0));
  }
  thread_local libdeflate_compressor* c = nullptr;
  thread_local int c_level = -1;
  if (c_level != level) {
    if (c) libdeflate_free_compressor(c);
    c = libdeflate_alloc_compressor(level);
    c_level = level;
  }
  std::vector<unsigned char> z(libdeflate_zlib_compress_bound(c, raw.size()));
  const std::size_t zn = libdeflate_zlib_compress(c, raw.data(), raw.size(), z.data(), z.size());
  if (zn == 0) return false;
  const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  bytes.assign(sig, sig + 8);
  std::vector<unsigned char> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(rows.cols));
  put32(ihdr, static_cast<std::uint32_t>(rows.rows));
  ihdr.push_back(rows.depth() == CV_16U ? 16 : 8);
  ihdr.push_back(rows.channels() == 3 ? 2 : 0);
  for (int i = 0; i < 3; ++i) ihdr.push_back(0);  // deflate, adaptive filters, no interlace
  chunk(bytes, "IHDR", ihdr.data(), ihdr.size());
  chunk(bytes, "IDAT", z.data(), zn);
  chunk(bytes, "IEND", nullptr, 0);
  return true;
}
bool encode_libdeflate1(const cv::Mat& im, std::vector<unsigned char>& b) { return encode_libdeflate_level(im, b, 1); }
bool encode_libdeflate0(const cv::Mat& im, std::vector<unsigned char>& b) { return encode_libdeflate_level(im, b, 0); }
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_png_options SEQUENCE [RUNS] [MAX_IMAGES]\n");
    return 2;
  }
  const fs::path seq = argv[1];
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const int max_images = argc > 3 ? std::max(1, std::atoi(argv[3])) : 40;
  const std::vector<Setting> settings = {
      {"default (OpenCV: level 1, SUB filter, RLE)", {}},
      {"IMWRITE_PNG_COMPRESSION 0", {cv::IMWRITE_PNG_COMPRESSION, 0}},
      {"IMWRITE_PNG_COMPRESSION 1 (libpng's filters)", {cv::IMWRITE_PNG_COMPRESSION, 1}},
      {"STRATEGY_HUFFMAN_ONLY", {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY}},
      {"STRATEGY_FIXED", {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_FIXED}},
      {"STRATEGY_FILTERED", {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_FILTERED}},
      {"STRATEGY_DEFAULT", {cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_DEFAULT}},
#ifdef LCTRACK_BENCH_SPNG
      {"libspng 0.7 (SUB, zlib level 1, Z_RLE)", {}, encode_spng},
#endif
#ifdef LCTRACK_BENCH_LIBDEFLATE
      {"libdeflate 1.14 level 1 (SUB)", {}, encode_libdeflate1},
      {"libdeflate 1.14 level 0 (SUB, stored)", {}, encode_libdeflate0},
#endif
  };
  std::printf("%-46s %-7s %12s %12s %12s\n", "setting", "kind", "cpu ms/img", "wall ms/img", "bytes/img");
  for (const char* kind : {"cam0", "mask0", "depth0"}) {
    const fs::path dir = seq / kind;
    if (!fs::is_directory(dir)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.path().extension() == ".png") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    if (static_cast<int>(files.size()) > max_images) files.resize(static_cast<std::size_t>(max_images));
    std::vector<cv::Mat> images;
    for (const fs::path& f : files) images.push_back(cv::imread(f.string(), cv::IMREAD_UNCHANGED));
    std::vector<unsigned char> bytes;
    for (const Setting& s : settings) {
      std::vector<double> cpu, wall;
      double size = 0;
      for (int r = 0; r < runs; ++r) {
        const double c0 = thread_cpu_ms();
        const auto w0 = std::chrono::steady_clock::now();
        std::size_t total = 0;
        for (const cv::Mat& im : images) {
          if (!(s.encode ? s.encode(im, bytes) : cv::imencode(".png", im, bytes, s.params))) {
            std::fprintf(stderr, "%s: %s: cannot encode\n", kind, s.name);
            return 1;
          }
          total += bytes.size();
        }
        wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - w0).count() / images.size());
        cpu.push_back((thread_cpu_ms() - c0) / images.size());
        size = static_cast<double>(total) / images.size();
      }
      for (const cv::Mat& im : images) {  // lossless: the same pixels back (decoded by OpenCV's libpng)
        if (s.encode) s.encode(im, bytes);
        else cv::imencode(".png", im, bytes, s.params);
        const cv::Mat back = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
        if (back.type() != im.type() || back.size() != im.size() || cv::norm(back, im, cv::NORM_INF) != 0) {
          std::fprintf(stderr, "%s: %s: decoded pixels differ\n", kind, s.name);
          return 1;
        }
      }
      std::printf("%-46s %-7s %12.2f %12.2f %12.0f\n", s.name, kind, median(cpu), median(wall), size);
    }
  }
  return 0;
}
