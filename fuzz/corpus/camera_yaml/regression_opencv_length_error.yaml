%YAML:1.0
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   : dtd
   data: [ 525., 0., 319.5, 0., 525., 2391
   cols: 5
   dt: d
   data: [ 0.1, -0.2, 0., 0., 0.05 ]
depth_scale: 0.001
camera_height_m: 1.2
camera_pitch_deg: 4.0
fps: 30
