/*
 * replay.c: a walk through a scenario driven through the C API, recorded for
 * tests/replay.rs, which replays the same inputs through control::step in Rust and
 * compares every tau bit for bit.
 *
 *     replay SCENARIO METHOD TICKS RECORD [COMMAND]   (METHOD "-": the scenario's)
 *
 * COMMAND, when given, is mp_options.command: "limits" (the robot preset with torque
 * limits of 3 N m on every other joint, a 200 N m/s torque-rate limit, a wide
 * position margin with repulsion) or "wrench" (a tank that starts empty and fills
 * slowly, so that it holds changes back; contact decided from a measured force with
 * hysteresis). Every walk also drives the real-robot inputs: the contact
 * given and lost (every 0.3 s), a measured force swinging across the thresholds, a
 * period that varies about 1 ms, and a restart at 1.2 s.
 *
 * The walk: q swings about the scenario's q (up to 0.04 rad per joint, at most about
 * 0.2 rad/s, so the arm stays near its obstacles) and every obstacle sweeps 0.1 m away from the link nearest it and back, twice,
 * along the normal of the first tick's chosen point, turning about z as it goes, so obstacle
 * points leave and come back. Every fifth tick is mp_apply (gains held) instead of
 * mp_step. RECORD gets doubles: n, obstacles, ticks; then per tick: law (0 step,
 * 1 apply), q, qdot, q_d, contact, force (3), period, restart, each obstacle's position
 * and row-major rotation, the status, tau (NaN when the call failed), row-major K_j
 * (applied) and K_g (target), chosen points, rank, realizable, bounded, tank level,
 * held back, saturated, near a position limit, in contact, self-motion directions, the
 * saturation (n) and the near-limit flags (n).
 */
#include <math.h>
#include <stdbool.h>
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
    if (argc != 5 && argc != 6) {
        fprintf(stderr, "usage: replay SCENARIO METHOD TICKS RECORD [limits|wrench]\n");
        return 2;
    }
    mp_options options = mp_options_default();
    if (strcmp(argv[2], "-") != 0) options.method = argv[2];
    long ticks = strtol(argv[3], NULL, 10);
    mp_controller *ctl = NULL;
    /* The scenario's dof, for the limits' text: a first controller without options. */
    mp_status s = mp_controller_from_file(argv[1], &options, &ctl);
    if (s != MP_OK) fail(NULL, "mp_controller_from_file", s);
    size_t n = 0, obstacles = 0;
    if ((s = mp_dof(ctl, &n)) != MP_OK) fail(ctl, "mp_dof", s);
    char command[1024] = "";
    if (argc == 6) {
        if (strcmp(argv[5], "limits") == 0) {
            size_t used = (size_t)snprintf(command, sizeof command,
                                           "preset = \"robot\"\ntorque_rate_limit = 200\n"
                                           "position_margin = 2.9\nposition_repulsion = 5\n"
                                           "torque_limit = [");
            for (size_t j = 0; j < n && used < sizeof command; j++)
                used += (size_t)snprintf(command + used, sizeof command - used, "%s%s",
                                         j ? ", " : "", j % 2 ? "1000" : "3");
            if (used < sizeof command) snprintf(command + used, sizeof command - used, "]\n");
        } else if (strcmp(argv[5], "wrench") == 0) {
            snprintf(command, sizeof command,
                     "tank = true\ntank_initial = 0\ntank_fill = 0.1\ncontact_detection = \"wrench\"\n"
                     "contact_make = 5\ncontact_lose = 2\n");
        } else {
            fprintf(stderr, "replay: unknown command variant %s\n", argv[5]);
            return 2;
        }
        options.command = command;
        if ((s = mp_controller_free(ctl)) != MP_OK) fail(NULL, "mp_controller_free", s);
        if ((s = mp_controller_from_file(argv[1], &options, &ctl)) != MP_OK)
            fail(NULL, "mp_controller_from_file with a command", s);
    }
    if ((s = mp_obstacle_count(ctl, &obstacles)) != MP_OK) fail(ctl, "mp_obstacle_count", s);
    double *q0 = calloc(n, sizeof(double)), *q = calloc(n, sizeof(double));
    double *qdot = calloc(n, sizeof(double)), *tau = calloc(n, sizeof(double));
    double *k = calloc(n * n, sizeof(double)), *kg = calloc(n * n, sizeof(double));
    double *saturation = calloc(n, sizeof(double));
    bool *near = calloc(n, sizeof(bool));
    double *nearf = calloc(n, sizeof(double));
    double *p0 = calloc(3 * obstacles + 1, sizeof(double));
    double *r0 = calloc(9 * obstacles + 1, sizeof(double));
    double *away = calloc(3 * obstacles + 1, sizeof(double));
    char (*names)[256] = calloc(obstacles + 1, sizeof *names);
    if (!q0 || !q || !qdot || !tau || !k || !kg || !saturation || !near || !nearf || !p0 || !r0 ||
        !away || !names)
        return 3;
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
        /* The real robot's inputs: contact lost for 0.3 s of every 0.6 s, a force of
         * 0 .. 8 N (thresholds 2 and 5), a period of 0.8 .. 1.2 ms, a restart at 1.2 s. */
        int contact = (tick / 300) % 2 == 0;
        double force[3] = {4.0 * (1.0 - cos(2.0 * pi * t / 0.7)), 0.5, -0.25};
        double period = 1e-3 * (1.0 + 0.2 * sin(2.0 * pi * t / 0.45));
        int restart = tick == 1200;
        put1(f, contact ? 1.0 : 0.0);
        put(f, force, 3);
        put1(f, period);
        put1(f, restart ? 1.0 : 0.0);
        if ((s = mp_set_contact(ctl, contact)) != MP_OK) fail(ctl, "mp_set_contact", s);
        if ((s = mp_set_measured_force(ctl, force, 3)) != MP_OK) fail(ctl, "mp_set_measured_force", s);
        if ((s = mp_set_period(ctl, period)) != MP_OK) fail(ctl, "mp_set_period", s);
        if (restart && (s = mp_restart(ctl)) != MP_OK) fail(ctl, "mp_restart", s);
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
        if ((ks = mp_target_stiffness(ctl, kg, n * n)) != MP_OK) fail(ctl, "mp_target_stiffness", ks);
        put(f, kg, n * n);
        put1(f, info.tank_level);
        put1(f, info.held_back ? 1.0 : 0.0);
        put1(f, info.saturated ? 1.0 : 0.0);
        put1(f, info.near_position_limit ? 1.0 : 0.0);
        put1(f, info.in_contact ? 1.0 : 0.0);
        put1(f, (double)info.self_motion_directions);
        if ((ks = mp_saturation(ctl, saturation, n)) != MP_OK) fail(ctl, "mp_saturation", ks);
        put(f, saturation, n);
        if ((ks = mp_near_position_limit(ctl, near, n)) != MP_OK) fail(ctl, "mp_near_position_limit", ks);
        for (size_t j = 0; j < n; j++) nearf[j] = near[j] ? 1.0 : 0.0;
        put(f, nearf, n);
    }
    if (fclose(f) != 0) {
        perror(argv[4]);
        return 1;
    }
    if ((s = mp_controller_free(ctl)) != MP_OK) fail(NULL, "mp_controller_free", s);
    free(q0), free(q), free(qdot), free(tau), free(k), free(kg), free(saturation), free(near);
    free(nearf), free(p0), free(r0), free(away), free(names);
    return 0;
}
