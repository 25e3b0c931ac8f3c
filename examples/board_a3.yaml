%YAML:1.0
# 5x6 tag36h11 AprilTag grid, 38 mm tags, 11.4 mm gaps, for one A3 (or Tabloid) sheet. Print
# it with: mdq-board --board examples/board_a3.yaml --paper a3 --pdf board_a3.pdf
# and print at 100 % (actual size). Layout: drivers/vision/board.h (layout mdq).
name: "mdq A3 board"
target_type: aprilgrid
tagCols: 5
tagRows: 6
tagSize: 0.038
tagSpacing: 0.3
family: tag36h11
firstId: 0
