%YAML:1.0
# 4x5 tag36h11 AprilTag grid, 30 mm tags, 9 mm gaps, for one A4 (or Letter) sheet. Print it
# with: mdq-board --board examples/board_a4.yaml --paper a4 --pdf board_a4.pdf
# and print at 100 % (actual size). Layout: drivers/vision/board.h (layout mdq).
name: "mdq A4 board"
target_type: aprilgrid
tagCols: 4
tagRows: 5
tagSize: 0.03
tagSpacing: 0.3
family: tag36h11
firstId: 0
