%YAML:1.0
---
# camera placed by gaitlift synth beside walk_procedural.bvh
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.2221387755102023e+02, 0., 3.2251549999999997e+02, 0.,
       9.1351374663072772e+02, 2.3247737000000001e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
rotation_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ -6.1232339957367660e-17, 0., 1., 0., -1., 0., 1., 0.,
       6.1232339957367660e-17 ]
translation: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 4.7878788333333318e-02, 1., 6. ]
