%YAML:1.0
---
# A studio camera as people walking a loop are filmed: 640x480, ~46 degrees wide.
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 760., 0., 319.5, 0., 760., 239.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
