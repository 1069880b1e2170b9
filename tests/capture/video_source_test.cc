// A video file through the video plugin (pif_video.so): frames decoded in order with their
// timestamps, and one line for a file that is no video.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>

#include "capture/frame_sources.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

TEST(VideoSource, FramesOfAnMjpegFileComeThroughThePlugin) {
  const fs::path path =
      fs::temp_directory_path() / ("pif_video_" + std::to_string(::getpid()) + ".avi");
  constexpr int kFrames = 5;
  {
    cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(64, 48));
    if (!writer.isOpened()) GTEST_SKIP() << "this OpenCV cannot write MJPEG AVI";
    for (int i = 0; i < kFrames; ++i)
      writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * i, 0, 0)));
  }
  std::unique_ptr<FrameSource> source;
  const Status s = OpenFrameSource({"video", path.string()}, CameraSettings{}, &source);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_NE(source->Describe().find("10"), std::string::npos) << source->Describe();
  int frames = 0;
  for (bool end = false;;) {
    Frame f;
    ASSERT_TRUE(source->Next(&f, &end).ok());
    if (end) break;
    EXPECT_EQ(f.width, 64);
    EXPECT_EQ(f.channels, 3);
    constexpr double kMjpegCodeError = 6;  // a flat blue frame through JPEG
    EXPECT_NEAR(f.pixels[2 * f.plane_size()], 40 * frames, kMjpegCodeError);  // blue plane
    ++frames;
  }
  EXPECT_EQ(frames, kFrames);
  fs::remove(path);
}

TEST(VideoSource, AFileThatIsNoVideoIsOneLine) {
  const fs::path path =
      fs::temp_directory_path() / ("pif_novideo_" + std::to_string(::getpid()) + ".mp4");
  std::ofstream(path) << "not a video";
  std::unique_ptr<FrameSource> source;
  const Status s = OpenFrameSource({"video", path.string()}, CameraSettings{}, &source);
  EXPECT_EQ(s.code(), StatusCode::kInvalidInput) << s.message();
  fs::remove(path);
}

}  // namespace
}  // namespace pif
