%YAML:1.0
---
# mdqd configuration (OpenCV FileStorage YAML: keep comments on their own lines).
# Every key is optional except cameras. Relative paths are resolved against this file's
# directory. Paths never come from messages.
#
# lcm_url: default LCM's default, udpm://239.255.76.67:7667?ttl=0 (this host only)
# publish_url: default the lcm_url
channels:
  fs100_pose: FS100_POSE
  tag_detections: MDQ_TAG_DETECTIONS
  target_pose: MDQ_TARGET_POSE
  calibration: MDQ_CALIBRATION
  status: MDQ_STATUS
  guidance: MDQ_GUIDANCE
# guidance_t: with a plan (plan: STATIONS.csv in a camera's entry, mdq-plan's
# --out-csv for that camera's arm) a station is visited by an accepted sample this close
plan_tolerance_mm: 2.0
plan_tolerance_deg: 0.5
# refined | reprojection (default refined). reprojection: X, Y are then refitted to the tag
# corners of the judged stations (as mdq-calibrate --method reprojection), for
# cameras with intrinsics and board; a camera with target_pose_t input only stays refined
# (a warning at start, "method_note" in --result)
method: refined
# settle | interpolate
pairing: settle
# settle: the robot is still when it moved less than these over the window ...
settle_window_ms: 200
settle_translation_mm: 0.1
settle_rotation_deg: 0.01
# ... and then this many images are averaged into the station's one sample
settle_images: 5
# bracketing robot poses at most this far apart (interpolate, settle)
max_gap_ms: 50
# late / out-of-order messages are tolerated within this window
reorder_window_ms: 500
# tag detections with more corrected bits or a lower margin are dropped
max_hamming: 1
min_decision_margin: 20
# board poses with a larger RMS reprojection error are refused
max_reprojection_px: 2.0
# single tag: refuse when max(rms_best, 0.12 px) / rms_second of the two IPPE solutions
# (compared before refinement; drivers/vision/board.h SINGLE-TAG AMBIGUITY) exceeds this
max_ambiguity: 0.5
# auto (estimated by correlating angular speeds) or microseconds;
# robot time = camera time + offset
clock_offset: auto
max_clock_offset_ms: 1000
# journal: /var/lib/mdqd
journal_fsync: 1
# weight every sample by its board pose covariance (1; 0 = unweighted, --no-pose-covariance):
# mdqd's own from tag_detections_t, or target_pose_cov_t on <target_pose channel>_COV
pose_covariance: 1
# the corner bias model of mdqd's own pose covariance from tag_detections_t (docs/vision.md):
# edge (default): mdq-detect's per-edge bias by the cell size across each edge (board.h EDGE
# BIAS; tags with cells of at least 2.5 px taken as refined, as mdq-detect refines them);
# radial: every corner corner_bias_px from its tag's centre (0.01 for mdq-detect's refined
# corners, 0.15 for plain AprilTag corners; corner_bias_px set alone implies radial)
corner_model: edge
# corner_bias_px: 0.1
# groups: the tool number each control group's poses must carry (default 0). HSES reports
# the TCP of the tool in its reply, not the flange, so X is relative to this tool's TCP
# (eye-in-hand X = T_tcp_cam; eye-to-hand Y = T_tcp_target). Tool 0 is the flange unless
# its tool file was set. Poses with another tool (a tool change mid-session) are rejected
# and counted as reason "tool".
groups:
  - group: 1
    tool: 0
  - group: 2
    tool: 0
cameras:
  # group: the arm carrying this camera's board (eye-to-hand) or the camera (eye-in-hand)
  - name: ca_1
    group: 1
    setup: eye-to-hand
    intrinsics: sim_camera.yaml
    board: sim_board.yaml
  - name: ca_2
    group: 2
    setup: eye-to-hand
    intrinsics: sim_camera.yaml
    board: sim_board.yaml
