%YAML:1.0
# 6x6 tag36h11 grid, 60 mm tags (0.45 m board): seen at 0.4-2.0 m by tests/test_reproj.cpp
# and the reprojection bench (issue 14.3).
target_type: aprilgrid
tagCols: 6
tagRows: 6
tagSize: 0.06
tagSpacing: 0.3
family: tag36h11
firstId: 0
