%YAML:1.0
---
# A phone's main camera at 1280x720 (fx 1050 px: ~63 degrees wide), never told to the solver in the auto case.
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1050., 0., 639.5, 0., 1050., 359.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
