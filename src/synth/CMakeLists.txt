gaitlift_add_library(NAME gaitlift_synth
  SRCS mocap_joints.cc synth.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::camera gaitlift::io)
