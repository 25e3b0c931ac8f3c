# A ChArUco board as OpenCV's cv::aruco::CharucoBoard::create(5, 7, 0.035, 0.026,
# DICT_5X5_100) draws it (easy_handeye's and moveit_calibration's kind of board):
# 5 x 7 squares of 35 mm, markers 26 mm, ids 0-16; 4 x 6 = 24 inner corners (charuco ids
# 0-23). Board frame: OpenCV's (drivers/vision/board.h POINT GRIDS).
target_type: charuco
squaresX: 5
squaresY: 7
squareSize: 0.035
markerSize: 0.026
dictionary: DICT_5X5_100
firstId: 0
name: "charuco 5x7 DICT_5X5_100"
