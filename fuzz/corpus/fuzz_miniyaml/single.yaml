%YAML:1.0
---
target_type: aprilgrid
tagCols: 1
tagRows: 1
tagSize: 0.1
tagSpacing: 0
firstId: 7
family: tag25h9
