# render_stations.sh - sourced (`. "$SRC/tests/render_stations.sh"`) by the end-to-end tests
# that run mdqd on rendered stations (test_detect_mdqd.sh, test_reproj_mdqd.sh,
# test_mdqd_cov_e2e.sh): N stations of a known X (test_detect_gen: eye-to-hand, camera fixed,
# board on the flange), IMAGES images each (make_station_log stage), mdq-detect's LCM log of
# them, that log merged with the robot's fs100_pose_t (make_station_log merge), and mdqd's
# config for camera CAM (settle pairing).
# Needs DET GEN MSL SRC W N IMAGES CAM set; sets B and K (the board and the camera).
B=$SRC/examples/board_6x6.yaml
K=$SRC/examples/camera_1280x720.yaml

# render_stations SEED [NEAR_M FAR_M]: a fresh $W with gen/ (robot.csv, truth.txt, the
# renderings) and img/ (IMAGES copies per station)
render_stations() {
    rm -rf "$W" && mkdir -p "$W/gen" "$W/img"
    "$GEN" "$B" "$K" "$W/gen" $N "$@"
    "$MSL" stage "$W/gen/robot.csv" $IMAGES "$W/img"
}

# detect_stations [mdq-detect options]: $W/det.lcmlog (tag_detections_t, target_pose_t,
# target_pose_cov_t) of $W/img for camera CAM
detect_stations() {
    "$DET" --intrinsics "$K" --board "$B" --camera $CAM --quiet "$@" \
        --publish-url "file://$W/det.lcmlog?mode=w" "$W/img"
}

# merge_stations OUT [make_station_log merge options]: $W/det.lcmlog with the robot's poses
merge_stations() {
    out=$1
    shift
    "$MSL" merge "$W/gen/robot.csv" $IMAGES "$W/det.lcmlog" 1 "$out" "$@"
}

# mdqd_yaml FILE [LINE...]: mdqd's config (settle pairing, settle_images IMAGES, camera CAM
# with K and B); each LINE goes in as it is, before cameras:
mdqd_yaml() {
    f=$1
    shift
    {
        printf '%%YAML:1.0\n---\n'
        for line in "$@"; do printf '%s\n' "$line"; done
        cat <<EOF
pairing: settle
settle_images: $IMAGES
clock_offset: 0
cameras:
  - name: $CAM
    group: 1
    setup: eye-to-hand
    intrinsics: "$K"
    board: "$B"
EOF
    } > "$f"
}
