gaitlift_add_library(NAME gaitlift_retarget
  SRCS avatar.cc retargeter.cc rig_retarget.cc
  PUBLIC_LINK_LIBS gaitlift::core gaitlift::anim)
