gaitlift_add_test(NAME core_test LABEL unit/core
  SRCS core/text_test.cc core/atomic_file_test.cc core/heap_test.cc
  LINK_LIBS gaitlift::core)
gaitlift_add_test(NAME io_test LABEL unit/io
  SRCS io/tracks_csv_test.cc
  LINK_LIBS gaitlift::io)
gaitlift_add_test(NAME camera_test LABEL unit/camera
  SRCS camera/camera_model_test.cc
  LINK_LIBS gaitlift::camera opencv_core opencv_calib3d)
gaitlift_add_test(NAME bvh_test LABEL unit/bvh
  SRCS bvh/bvh_reader_test.cc
  LINK_LIBS gaitlift::io gaitlift_test_support)
gaitlift_add_test(NAME anim_test LABEL unit/anim
  SRCS anim/rotation_test.cc
  LINK_LIBS gaitlift::anim)
gaitlift_add_test(NAME synth_test LABEL unit/synth
  SRCS synth/synth_test.cc
  LINK_LIBS gaitlift::synth gaitlift::io gaitlift_test_support assimp::assimp opencv_core opencv_calib3d)
gaitlift_add_test(NAME reconstruct_test LABEL unit/reconstruct
  SRCS reconstruct/metrics_test.cc reconstruct/leg_reconstructor_test.cc reconstruct/paper_ga_test.cc
       reconstruct/leg_observation_cost_test.cc reconstruct/ankle_costs_test.cc reconstruct/least_squares_test.cc
       reconstruct/sparse_cholesky_test.cc reconstruct/edge_on_legs_test.cc
  LINK_LIBS gaitlift::reconstruct gaitlift::reconstruct_ceres gaitlift::synth gaitlift_test_support Ceres::ceres)
target_include_directories(reconstruct_test PRIVATE ${PROJECT_SOURCE_DIR}/src/reconstruct)
gaitlift_add_test(NAME exporters_test LABEL unit/exporters
  SRCS exporters/exporters_test.cc exporters/gltf_rig_test.cc
  LINK_LIBS gaitlift::export_bvh gaitlift::export_gltf gaitlift::retarget gaitlift::synth gaitlift_test_support)
gaitlift_add_test(NAME swap_repair_test LABEL unit/io
  SRCS io/swap_repair_test.cc
  LINK_LIBS gaitlift::io gaitlift::synth gaitlift_test_support)
gaitlift_add_test(NAME vision_test LABEL unit/vision
  SRCS vision/calibration_test.cc vision/marker_tracker_test.cc
  LINK_LIBS gaitlift::vision gaitlift::synth gaitlift_test_support opencv_core opencv_imgcodecs opencv_videoio)
