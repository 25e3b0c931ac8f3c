# An asymmetric circle grid as Kalibr's target YAML writes it (read unchanged): 4 circles per
# row, 11 rows (odd: its orientation is known), rows 20 mm apart, circles 40 mm apart along a
# row, 8 mm diameter (mdq-board draws 0.4 x spacingMeters); OpenCV's 4 x 11 sample pattern.
# drivers/vision/board.h POINT GRIDS.
target_type: 'circlegrid'   #gridtype
targetCols: 4               #number of circles (cols)
targetRows: 11              #number of circles (rows)
spacingMeters: 0.02         #distance between circles [m]
asymmetricGrid: True        #use asymmetric circle grid (opencv)
