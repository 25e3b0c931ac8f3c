# A checkerboard as Kalibr's target YAML writes it (read unchanged by mdq-detect / mdq-board):
# 7 x 6 INNER corners = 8 x 7 squares of 30 mm (even x odd squares: its orientation is
# known; drivers/vision/board.h POINT GRIDS). Origin at the inner corner of the black
# top-left square, x right, y down, z into the board.
target_type: 'checkerboard' #gridtype
targetCols: 7               #number of internal chessboard corners
targetRows: 6               #number of internal chessboard corners
rowSpacingMeters: 0.03      #size of one chessboard square [m]
colSpacingMeters: 0.03      #size of one chessboard square [m]
