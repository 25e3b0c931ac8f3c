%YAML:1.0
# 6x6 tag36h11 AprilTag grid, 40 mm tags, 12 mm gaps (Kalibr aprilgrid keys; see
# drivers/vision/board.h for the layout). Print it with: mdq-board --board board_6x6.yaml
target_type: aprilgrid
tagCols: 6
tagRows: 6
tagSize: 0.04
tagSpacing: 0.3
family: tag36h11
firstId: 0
