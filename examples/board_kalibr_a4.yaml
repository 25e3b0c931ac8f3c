# Kalibr's aprilgrid (as kalibr_create_target_pdf draws it: tag 0 bottom left, 2-cell black
# borders, black squares at the tag corners) for one A4 sheet: 4x5 tag36h11, 28 mm tags,
# gaps 0.3 x 28 = 8.4 mm. Kalibr reads this file as it is (its keys, plus mdq's layout and
# name). Poses are in Kalibr's target frame (origin at tag 0's bottom-left corner, y up).
# Print: mdq-board --board examples/board_kalibr_a4.yaml --paper a4 --pdf kalibr_a4.pdf
target_type: 'aprilgrid' #gridtype
tagCols: 4               #number of apriltags
tagRows: 5               #number of apriltags
tagSize: 0.028           #size of apriltag, edge to edge [m]
tagSpacing: 0.3          #ratio of space between tags to tagSize
layout: kalibr
name: "Kalibr aprilgrid A4"
