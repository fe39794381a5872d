%YAML:1.0
image_width: 640
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 520., 0., 320., 0., 518., 240., 0., 0., 1. ]
