/*
 * calibration_msg.c - mdq's LCM messages from an INSTALLED mdq-dev (mdq::lcmtypes or
 * pkg-config mdqlcm): reads the "refined w x y z w' x' y' z'" line that calibrate prints,
 * publishes it as an mdq_calibration_t (the message mdqd publishes on MDQ_CALIBRATION),
 * receives it back through a subscription and prints the decoded X:
 *   received <camera> <status> <samples> w x y z w' x' y' z'
 *
 *   ./calibrate --units m FILE.csv | ./calibration_msg [LCM_URL]   (default memq://)
 */
#include <stdio.h>
#include <string.h>

#include <lcm/lcm.h>
#include <mdq_calibration_t.h>

static int received;

static void on_calibration(const lcm_recv_buf_t *rbuf, const char *channel,
                           const mdq_calibration_t *msg, void *user)
{
    (void)rbuf;
    (void)channel;
    (void)user;
    printf("received %s %s %d", msg->camera, msg->status, (int)msg->samples);
    for (int k = 0; k < 8; k++) printf(" %.17g", msg->dq[k]);
    printf("\n");
    received++;
}

int main(int argc, char **argv)
{
    const char *url = argc > 1 ? argv[1] : "memq://";
    char label[32];
    double dq[8];
    char line[1024];
    int got = 0;
    while (!got && fgets(line, sizeof line, stdin))
        got = sscanf(line, "%31s %lf %lf %lf %lf %lf %lf %lf %lf", label, &dq[0], &dq[1],
                     &dq[2], &dq[3], &dq[4], &dq[5], &dq[6], &dq[7]) == 9 &&
              strcmp(label, "refined") == 0;
    if (!got) {
        fprintf(stderr, "calibration_msg: no 'refined' line with 8 numbers on stdin\n");
        return 1;
    }
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        fprintf(stderr, "calibration_msg: cannot open LCM %s\n", url);
        return 1;
    }
    mdq_calibration_t_subscribe(lcm, "MDQ_CALIBRATION", on_calibration, NULL);
    mdq_calibration_t msg;
    memset(&msg, 0, sizeof msg);
    msg.utime = 0;
    msg.camera = "cam";
    msg.group = 1;
    msg.setup = "eye-to-hand";
    msg.status = "ok";
    msg.samples = 0;
    memcpy(msg.dq, dq, sizeof dq);
    msg.sigma_rotation_rad = msg.sigma_translation_mm = -1;
    msg.residual_rotation_rad = msg.residual_translation_mm = -1;
    if (mdq_calibration_t_publish(lcm, "MDQ_CALIBRATION", &msg) != 0) {
        fprintf(stderr, "calibration_msg: publish failed\n");
        lcm_destroy(lcm);
        return 1;
    }
    for (int i = 0; i < 10 && !received; i++) lcm_handle_timeout(lcm, 100);
    lcm_destroy(lcm);
    if (!received) {
        fprintf(stderr, "calibration_msg: nothing received on %s\n", url);
        return 1;
    }
    return 0;
}
