// OpenCV's image and video backends print their own diagnostics (libpng
// errors, GStreamer warnings) to stderr; gaitlift reports one clear line
// instead. Quiet silences them for the scope (CLI use, single-threaded).
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <opencv2/core/utils/logger.hpp>

namespace gaitlift::vision {

class QuietOpenCv {
 public:
  QuietOpenCv() : level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {
    saved_ = dup(STDERR_FILENO);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (saved_ >= 0 && null >= 0) dup2(null, STDERR_FILENO);
    if (null >= 0) close(null);
  }
  ~QuietOpenCv() {
    if (saved_ >= 0) {
      dup2(saved_, STDERR_FILENO);
      close(saved_);
    }
    cv::utils::logging::setLogLevel(level_);
  }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel level_;
  int saved_ = -1;
};

}  // namespace gaitlift::vision

#include <opencv2/videoio.hpp>
#include <string>

namespace gaitlift::vision {

// Opens a video file with FFmpeg, else OpenCV's own MJPG reader: never the
// GStreamer or camera backends (they probe devices and leak in doing so).
inline bool OpenVideo(cv::VideoCapture* cap, const std::string& path) {
  QuietOpenCv quiet;
  for (int api : {cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG}) {
    try {
      if (cap->open(path, api) && cap->isOpened()) return true;
    } catch (const cv::Exception&) {
    }
  }
  return false;
}

}  // namespace gaitlift::vision
