%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 900., 0., 320., 0., 910., 240., 0., 0., 1. ]
distortion_coefficients: [0.1, 0, 0, 0, 0]
rvec: [0.1, 0.2, 0.3]
tvec: [0, 1, 5]
