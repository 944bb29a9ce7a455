// consumer FRAME.png: loads the installed piston scenario, writes a frame and
// reads it back through the tracker's frame reader, and prints what it got.
#include <iostream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "lctrack/version.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/frame_io.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer FRAME.png\n";
    return 2;
  }
  try {
    const lct::Scenario scenario = lct::load_scenario(std::string(LCTRACK_DATA_DIR) + "/scenarios/piston/scenario.json");
    cv::imwrite(argv[1], cv::Mat(32, 48, CV_8UC3, cv::Scalar(10, 20, 30)));
    const cv::Mat frame = lct::read_colour_frame(argv[1], cv::Size(48, 32));
    std::cout << "lctrack " << lct::kVersion << ": " << scenario.name << ", " << scenario.mechanism.num_links()
              << " links; frame " << frame.cols << "x" << frame.rows << "\n";
  } catch (const lct::InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
