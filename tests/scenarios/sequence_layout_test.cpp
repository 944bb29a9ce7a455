#include <catch2/catch.hpp>

#include "scenarios/sequence_layout.hpp"

using namespace lct;

TEST_CASE("the sequence layout: image folders and frame files", "[scenarios][io]") {
  CHECK(image_folder_name(ImageKind::kColour, 0) == "cam0");
  CHECK(image_folder_name(ImageKind::kMask, 1) == "mask1");
  CHECK(image_folder_name(ImageKind::kDepth, 12) == "depth12");
  CHECK(frame_file_name(42) == "000042.png");
  CHECK(frame_file_name(1234567) == "1234567.png");
  for (const char* name : {"cam0", "mask1", "depth12", "cam007"}) {
    INFO(name);
    CHECK(is_image_folder_name(name));
  }
  REQUIRE(parse_frame_file_name(frame_file_name(42)).has_value());
  CHECK(*parse_frame_file_name(frame_file_name(42)) == 42);
  CHECK(*parse_frame_file_name("1234567.png") == 1234567);
  CHECK(*parse_frame_file_name("7.png") == 7);
  for (const char* name : {".png", "x.png", "000042.PNG", "000042.png.tmp.1.2", "-1.png", "+1.png", "12a.png",
                           "99999999999.png", "000042"}) {
    INFO(name);
    CHECK_FALSE(parse_frame_file_name(name).has_value());
  }
  // Folders a user may keep beside a sequence: synth --force leaves them.
  for (const char* name : {"cam", "camera_notes", "masks", "depth_old", "cam0x", "meshes", "left", "Cam0"}) {
    INFO(name);
    CHECK_FALSE(is_image_folder_name(name));
  }
}
