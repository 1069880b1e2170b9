#pragma once
// Image files for calibration as normalised grey. The one definition of grey: the channels' mean
// over the full scale, clipped where any channel is at its top code (FrameToGray); integer files
// are read as frames (ReadFrameFile's FrameFromImage) and made grey by it too.

#include <opencv2/core/mat.hpp>
#include <string>

#include "pif/io/frame_source.h"
#include "pif/util/status.h"

namespace pif {

// Reads an image file as CV_32FC1 in [0, 1] (colour averaged; 8-bit / 255, 16-bit / 65535, float
// as is). With `clipped`, also a CV_8UC1 mask, 255 where a channel is clipped, so the mean is not
// linear in light: 8-bit at 255, 16-bit at or above 65472 (10- to 16-bit data high-aligned); none
// for float.
// NotFound / InvalidInput naming the path.
Status ReadGrayImage(const std::string& path, cv::Mat* gray, cv::Mat* clipped = nullptr);
// Reads an image file unchanged (depth and channels kept), for the response fit.
Status ReadRawImage(const std::string& path, cv::Mat* image);
// A frame as CV_32FC1 in [0, 1]: the channels averaged, divided by the bit depth's maximum. With
// `clipped`, also a CV_8UC1 mask, 255 where a channel is at or above `clip_code` (<= 0: that
// maximum).
cv::Mat FrameToGray(const Frame& frame, cv::Mat* clipped = nullptr, int clip_code = 0);
// Writes a BGR or grey 8-bit image as PNG, atomically.
Status WritePng(const std::string& path, const cv::Mat& image);

}  // namespace pif
