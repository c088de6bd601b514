/*
 * replay.c: a walk through a scenario driven through the C API, recorded for
 * tests/replay.rs, which replays the same inputs through control::step in Rust and
 * compares every tau bit for bit.
 *
 *     replay SCENARIO METHOD TICKS RECORD      (METHOD "-": the scenario's)
 *
 * The walk: q swings about the scenario's q (up to 0.04 rad per joint, at most about
 * 0.2 rad/s, so the arm stays near its obstacles) and every obstacle sweeps 0.1 m away from the link nearest it and back, twice,
 * along the normal of the first tick's chosen point, turning about z as it goes, so obstacle
 * points leave and come back. Every fifth tick is mp_apply (gains held) instead of
 * mp_step. RECORD gets doubles: n, obstacles, ticks; then per tick: law (0 step,
 * 1 apply), q, qdot, q_d, each obstacle's position and row-major rotation, the status,
 * tau (NaN when the call failed), row-major K_j, chosen points, rank, realizable, bounded.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "multipoint.h"

static void fail(const mp_controller *ctl, const char *what, mp_status s) {
    char message[2048];
    mp_last_error(ctl, message, sizeof message);
    fprintf(stderr, "replay: %s: status %d: %s\n", what, (int)s, message);
    exit(1);
}

static void put(FILE *f, const double *x, size_t count) {
    if (fwrite(x, sizeof(double), count, f) != count) {
        perror("replay: write");
        exit(1);
    }
}

static void put1(FILE *f, double x) { put(f, &x, 1); }

int main(int argc, char **argv) {
    const double pi = 3.14159265358979323846;
    if (argc != 5) {
        fprintf(stderr, "usage: replay SCENARIO METHOD TICKS RECORD\n");
        return 2;
    }
    mp_options options = mp_options_default();
    if (strcmp(argv[2], "-") != 0) options.method = argv[2];
    long ticks = strtol(argv[3], NULL, 10);
    mp_controller *ctl = NULL;
    mp_status s = mp_controller_from_file(argv[1], &options, &ctl);
    if (s != MP_OK) fail(NULL, "mp_controller_from_file", s);
    size_t n = 0, obstacles = 0;
    if ((s = mp_dof(ctl, &n)) != MP_OK) fail(ctl, "mp_dof", s);
    if ((s = mp_obstacle_count(ctl, &obstacles)) != MP_OK) fail(ctl, "mp_obstacle_count", s);
    double *q0 = calloc(n, sizeof(double)), *q = calloc(n, sizeof(double));
    double *qdot = calloc(n, sizeof(double)), *tau = calloc(n, sizeof(double));
    double *k = calloc(n * n, sizeof(double));
    double *p0 = calloc(3 * obstacles + 1, sizeof(double));
    double *r0 = calloc(9 * obstacles + 1, sizeof(double));
    double *away = calloc(3 * obstacles + 1, sizeof(double));
    char (*names)[256] = calloc(obstacles + 1, sizeof *names);
    if (!q0 || !q || !qdot || !tau || !k || !p0 || !r0 || !away || !names) return 3;
    if ((s = mp_scenario_q(ctl, q0, n)) != MP_OK) fail(ctl, "mp_scenario_q", s);
    for (size_t o = 0; o < obstacles; o++) {
        if ((s = mp_obstacle_name(ctl, o, names[o], sizeof names[o])) != MP_OK)
            fail(ctl, "mp_obstacle_name", s);
        if ((s = mp_get_obstacle_pose(ctl, o, p0 + 3 * o, r0 + 9 * o)) != MP_OK)
            fail(ctl, "mp_get_obstacle_pose", s);
        away[3 * o] = 1.0; /* without a chosen point: along x */
    }
    /* The first tick at the scenario's q: which way is away from each obstacle's link. */
    if ((s = mp_step(ctl, q0, qdot, q0, tau, n)) != MP_OK) fail(ctl, "first mp_step", s);
    mp_command_info info = {0};
    info.size = sizeof info;
    if ((s = mp_get_command_info(ctl, &info)) != MP_OK) fail(ctl, "mp_get_command_info", s);
    for (size_t i = 0; i < info.chosen_points; i++) {
        mp_chosen_point point = {0};
        point.size = sizeof point;
        if ((s = mp_get_chosen_point(ctl, i, &point)) != MP_OK) fail(ctl, "mp_get_chosen_point", s);
        memcpy(away + 3 * point.obstacle, point.normal, 3 * sizeof(double));
    }
    if ((s = mp_reset_selection(ctl)) != MP_OK) fail(ctl, "mp_reset_selection", s);

    FILE *f = fopen(argv[4], "wb");
    if (!f) {
        perror(argv[4]);
        return 1;
    }
    put1(f, (double)n);
    put1(f, (double)obstacles);
    put1(f, (double)ticks);
    for (long tick = 0; tick < ticks; tick++) {
        double t = 1e-3 * (double)tick;
        for (size_t j = 0; j < n; j++) {
            double w = 2.0 * pi * (0.7 + 0.37 * (double)j); /* 0.04 w: at most 0.2 rad/s */
            q[j] = q0[j] + 0.04 * sin(w * t + (double)j) / (1.0 + 0.5 * (double)j);
            qdot[j] = 0.04 * w * cos(w * t + (double)j) / (1.0 + 0.5 * (double)j);
        }
        int apply = tick % 5 == 4;
        put1(f, apply ? 1.0 : 0.0);
        put(f, q, n);
        put(f, qdot, n);
        put(f, q0, n);
        for (size_t o = 0; o < obstacles; o++) {
            /* 0 .. 0.1 m away and back every second; turning up to 0.2 rad about z. */
            double sweep = 0.05 * (1.0 - cos(2.0 * pi * t));
            double a = 0.2 * sin(2.0 * pi * t / 1.3), c = cos(a), sn = sin(a);
            double position[3], rotation[9];
            for (int i = 0; i < 3; i++) position[i] = p0[3 * o + i] + sweep * away[3 * o + i];
            const double *r = r0 + 9 * o;
            for (int j = 0; j < 3; j++) {
                rotation[0 * 3 + j] = c * r[0 * 3 + j] - sn * r[1 * 3 + j];
                rotation[1 * 3 + j] = sn * r[0 * 3 + j] + c * r[1 * 3 + j];
                rotation[2 * 3 + j] = r[2 * 3 + j];
            }
            put(f, position, 3);
            put(f, rotation, 9);
            if ((s = mp_set_obstacle_pose(ctl, names[o], position, rotation)) != MP_OK)
                fail(ctl, "mp_set_obstacle_pose", s);
        }
        s = apply ? mp_apply(ctl, q, qdot, q0, tau, n) : mp_step(ctl, q, qdot, q0, tau, n);
        put1(f, (double)s);
        if (s != MP_OK)
            for (size_t j = 0; j < n; j++) tau[j] = NAN;
        put(f, tau, n);
        mp_status ks = mp_joint_stiffness(ctl, k, n * n);
        if (ks != MP_OK) fail(ctl, "mp_joint_stiffness", ks);
        put(f, k, n * n);
        if ((ks = mp_get_command_info(ctl, &info)) != MP_OK) fail(ctl, "mp_get_command_info", ks);
        put1(f, (double)info.chosen_points);
        put1(f, (double)info.rank);
        put1(f, info.realizable ? 1.0 : 0.0);
        put1(f, info.bounded ? 1.0 : 0.0);
    }
    if (fclose(f) != 0) {
        perror(argv[4]);
        return 1;
    }
    if ((s = mp_controller_free(ctl)) != MP_OK) fail(NULL, "mp_controller_free", s);
    free(q0), free(q), free(qdot), free(tau), free(k), free(p0), free(r0), free(away), free(names);
    return 0;
}
