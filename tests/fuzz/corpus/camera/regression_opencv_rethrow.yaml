%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   :adta %YAML:1.0
-[ 90--
image_width: 640
0., 0., 320i.