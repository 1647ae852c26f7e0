# ArUco markers (DICT_4X4_50, ids 0 to 49) at known places on the table, for
#   foos vision calibrate --aruco example_aruco_markers.yaml --plane-image IMG ...
# Six markers lying flat on the field, facing the camera, near the corners and on the middle
# line. Measure where the centres of yours are (table frame, metres: origin at the field's
# centre, x toward the away goal, y along the rods) and list those; at least four must be seen.
z_m: 0.0           # the markers' height: on the field (the plane is then moved to the ball's)
markers:
  - {id: 0, table: [-0.55, -0.30]}
  - {id: 1, table: [-0.55, 0.30]}
  - {id: 2, table: [0.0, -0.30]}
  - {id: 3, table: [0.0, 0.30]}
  - {id: 4, table: [0.55, -0.30]}
  - {id: 5, table: [0.55, 0.30]}
