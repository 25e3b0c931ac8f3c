%YAML:1.0
---
# The board mdq-sim puts on each flange (Kalibr aprilgrid keys, see drivers/vision/board.h).
target_type: aprilgrid
tagCols: 4
tagRows: 4
tagSize: 0.05
tagSpacing: 0.3
family: tag36h11
firstId: 0
