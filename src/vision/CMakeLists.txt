gaitlift_add_library(NAME gaitlift_vision
  SRCS calibration.cc render.cc marker_tracker.cc preview.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::camera
  PRIVATE_LINK_LIBS opencv_core opencv_imgproc opencv_calib3d opencv_imgcodecs opencv_videoio opencv_aruco)
