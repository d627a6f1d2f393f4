header:
  stamp:
    sec: 1700000000
    nanosec: 123456789
  frame_id: camera_depth_optical_frame
height: 240
width: 320
distortion_model: plumb_bob
d:
- 0.1
- -0.2
- 0.0
- 0.0
- 0.0
k:
- 285.5
- 0.0
- 160.25
- 0.0
- 286.0
- 120.75
- 0.0
- 0.0
- 1.0
r:
- 1.0
- 0.0
- 0.0
- 0.0
- 1.0
- 0.0
- 0.0
- 0.0
- 1.0
binning_x: 0
binning_y: 0
roi:
  x_offset: 0
  y_offset: 0
  height: 0
  width: 0
  do_rectify: false
---
