%YAML:1.0
# Example intrinsics (OpenCV FileStorage, as calibrateCamera samples write them):
# 1280x720, f = 900 px, mild distortion. The camera bench_detect and the tests render.
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 900., 0., 639.5, 0., 900., 359.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.08, 0.05, 0.0005, -0.0003, 0. ]
