// The ArUco dictionaries a ChArUco board may use, by their OpenCV names.
#pragma once

#include <opencv2/aruco/dictionary.hpp>
#include <optional>
#include <string>

namespace gaitlift::vision {

inline std::optional<cv::aruco::PREDEFINED_DICTIONARY_NAME> ArucoDictionary(const std::string& name) {
  static const std::pair<const char*, cv::aruco::PREDEFINED_DICTIONARY_NAME> kNames[] = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},   {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250}, {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100}, {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},   {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50}};
  for (const auto& [n, d] : kNames) {
    if (name == n) return d;
  }
  return std::nullopt;
}

}  // namespace gaitlift::vision
