/* plan_truth_check.c - how many of a plan's stations lose tags in the real cell: each station
 * of STATIONS.csv (mdq-plan --out-csv) seen through the TRUE X and Y (not the guesses the
 * plan was made with), with no margin: a station loses tags when fewer than all of the
 * board's tags lie wholly inside the image.
 *   usage: plan_truth_check SETUP BOARD.yaml CAM.yaml "TRUE_X x y z qw qx qy qz" "TRUE_Y ..."
 *          STATIONS.csv
 *   prints "N stations, K lose tags (W worst: T of M tags)"; exit 0, 1 on bad input. */
#include <stdio.h>
#include <string.h>

#include "plan_cell.h"
#include "stations.h"

#define MAXST 512

int main(int argc, char **argv)
{
    static double E[MAXST][8];
    static int num[MAXST];
    if (argc != 7) return fprintf(stderr, "usage: see plan_truth_check.c\n"), 1;
    mdq_plan_cell c;
    memset(&c, 0, sizeof c);
    char err[512];
    c.setup = strcmp(argv[1], "eye-in-hand") == 0 ? MDQ_EYE_IN_HAND : MDQ_EYE_TO_HAND;
    if (mdq_board_load(argv[2], &c.board, err, sizeof err) != MDQ_BOARD_OK ||
        mdq_board_intrinsics_load(argv[3], &c.K, err, sizeof err) != MDQ_BOARD_OK)
        return fprintf(stderr, "plan_truth_check: %s\n", err), 1;
    mdq_plan_cell_defaults(&c);
    if (mdq_plan_parse_pose7(argv[4], c.X) != 0 || mdq_plan_parse_pose7(argv[5], c.Y) != 0)
        return fprintf(stderr, "plan_truth_check: bad pose\n"), 1;
    int n = 0, line = 0;
    const char *why = NULL;
    if (mdq_stations_read_csv(argv[6], E, num, MAXST, &n, &line, &why) != MDQ_STATIONS_OK)
        return fprintf(stderr, "plan_truth_check: %s:%d: %s\n", argv[6], line, why), 1;
    c.margin_px = 0;
    c.max_tilt_deg = 89;
    c.min_dist_mm = 1;
    c.max_dist_mm = 1e9;
    for (int k = 0; k < 6; k += 2) {
        c.box[k] = -1e9;
        c.box[k + 1] = 1e9;
    }
    int ntags = mdq_board_ntags(&c.board), lose = 0, worst = ntags;
    for (int i = 0; i < n; i++) {
        mdq_plan_station s;
        mdq_plan_evaluate(&c, E[i], &s, NULL, 0);
        if (s.tags_in_view < ntags) lose++;
        if (s.tags_in_view < worst) worst = s.tags_in_view;
    }
    printf("%d stations, %d lose tags (worst: %d of %d tags)\n", n, lose, worst, ntags);
    return 0;
}
