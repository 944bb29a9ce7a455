# bench_png_options: re-encodes a sequence's PNGs with each OpenCV PNG
# setting (compression level, strategy) and reports encode time and bytes per
# image kind; every variant is decoded and compared with the original pixels.
# libspng and libdeflate (Debian's libspng-dev, libdeflate-dev), when
# installed, are measured too; lctrack itself uses neither (BENCHMARKS.md).
add_executable(bench_png_options bench_png_options.cpp)
target_link_libraries(bench_png_options PRIVATE opencv_core opencv_imgcodecs opencv_imgproc)
find_library(LCTRACK_SPNG_LIBRARY spng)
find_path(LCTRACK_SPNG_INCLUDE spng.h)
find_package(ZLIB)
if(LCTRACK_SPNG_LIBRARY AND LCTRACK_SPNG_INCLUDE AND ZLIB_FOUND)
  target_compile_definitions(bench_png_options PRIVATE LCTRACK_BENCH_SPNG)
  target_include_directories(bench_png_options PRIVATE ${LCTRACK_SPNG_INCLUDE})
  target_link_libraries(bench_png_options PRIVATE ${LCTRACK_SPNG_LIBRARY} ZLIB::ZLIB)
endif()
find_library(LCTRACK_LIBDEFLATE_LIBRARY deflate)
find_path(LCTRACK_LIBDEFLATE_INCLUDE libdeflate.h)
if(LCTRACK_LIBDEFLATE_LIBRARY AND LCTRACK_LIBDEFLATE_INCLUDE)
  target_compile_definitions(bench_png_options PRIVATE LCTRACK_BENCH_LIBDEFLATE)
  target_include_directories(bench_png_options PRIVATE ${LCTRACK_LIBDEFLATE_INCLUDE})
  target_link_libraries(bench_png_options PRIVATE ${LCTRACK_LIBDEFLATE_LIBRARY})
endif()
