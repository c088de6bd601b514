/*
 * loop.c: the multipoint controller in a 1 kHz torque loop, from C99.
 *
 * The shipped iiwa scenario (robots/scenarios/iiwa14_obstacle.toml): the flange presses
 * on a compliant object, a post stands beside the elbow, and the link point nearest the
 * post is held stiff toward it. Perception tracks the post as it drifts 6 cm along y
 * over two seconds; the "robot" here moves a little about the desired configuration.
 * Each tick reads q and qdot, moves the post, and sends tau (N m) from mp_step.
 *
 * The command is made for a real torque interface (mp_options.command, the keys of a
 * scenario's [command] section): the "robot" preset moves the stiffness continuously,
 * pays for its changes from an energy tank, and keeps tau within the URDF's effort
 * limits and libfranka's 1000 N m/s (1 N m per tick). The contact is lost at t = 1 s
 * (the object taken away: the stiffness moves to the free arm's) and made again at
 * 1.5 s. The program checks what the interface needs: per tick |d tau| <= 1 N m, the
 * tank never below zero, the contact state as told.
 *
 *     cc -std=c99 loop.c $(pkg-config --cflags --libs multipoint) -lm -o loop
 *     ./loop robots/scenarios/iiwa14_obstacle.toml
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "multipoint.h"

#define TICKS 2000 /* 2 s at 1 kHz */
#define MAX_JOINTS 32

/* Prints the last error (of ctl, or of this thread when ctl is NULL) and exits. */
static void fail(const mp_controller *ctl, const char *call, mp_status status) {
    char message[1024];
    mp_last_error(ctl, message, sizeof message);
    fprintf(stderr, "%s failed (status %d): %s\n", call, (int)status, message);
    exit(1);
}

int main(int argc, char **argv) {
    const char *scenario = argc > 1 ? argv[1] : "robots/scenarios/iiwa14_obstacle.toml";
    mp_controller *ctl = NULL;
    mp_options options = mp_options_default();
    options.command = "preset = \"robot\"\n";
    mp_status s = mp_controller_from_file(scenario, &options, &ctl);
    if (s != MP_OK) fail(NULL, "mp_controller_from_file", s);

    size_t n = 0;
    if ((s = mp_dof(ctl, &n)) != MP_OK) fail(ctl, "mp_dof", s);
    if (n > MAX_JOINTS) {
        fprintf(stderr, "%zu joints: this example has room for %d\n", n, MAX_JOINTS);
        return 1;
    }
    /* Every buffer is the caller's, allocated once: the loop below allocates nothing. */
    double q_d[MAX_JOINTS], q[MAX_JOINTS], qdot[MAX_JOINTS], tau[MAX_JOINTS];
    double tau_last[MAX_JOINTS];
    if ((s = mp_scenario_q(ctl, q_d, n)) != MP_OK) fail(ctl, "mp_scenario_q", s);
    double post[3], rotation[9];
    if ((s = mp_get_obstacle_pose(ctl, 0, post, rotation)) != MP_OK)
        fail(ctl, "mp_get_obstacle_pose", s);
    const double post_y = post[1];

    int chosen_ticks = 0, saturated_ticks = 0, held_back_ticks = 0, free_ticks = 0;
    double peak_tau = 0.0, peak_step = 0.0, tank_min = INFINITY;
    for (int tick = 0; tick < TICKS; tick++) {
        double t = 1e-3 * tick;
        /* From the robot: joint positions and velocities (a small motion about q_d). */
        for (size_t j = 0; j < n; j++) {
            q[j] = q_d[j] + 0.01 * sin(t + (double)j);
            qdot[j] = 0.01 * cos(t + (double)j);
        }
        /* From perception: the post drifts along y (orientation unchanged: NULL). */
        post[1] = post_y + 0.03 * t;
        if ((s = mp_set_obstacle_pose(ctl, "post", post, NULL)) != MP_OK)
            fail(ctl, "mp_set_obstacle_pose", s);
        /* From the robot's side: the object is taken away at 1 s and put back at 1.5 s. */
        int contact = !(tick >= 1000 && tick < 1500);
        if ((s = mp_set_contact(ctl, contact)) != MP_OK) fail(ctl, "mp_set_contact", s);
        if ((s = mp_step(ctl, q, qdot, q_d, tau, n)) != MP_OK) fail(ctl, "mp_step", s);
        /* ... send tau to the robot here ... */

        mp_command_info info = {.size = sizeof info};
        if ((s = mp_get_command_info(ctl, &info)) != MP_OK) fail(ctl, "mp_get_command_info", s);
        if (info.in_contact != contact) {
            fprintf(stderr, "tick %d: the tick used contact %d, told %d\n", tick,
                    (int)info.in_contact, contact);
            return 1;
        }
        if (!(info.tank_level >= 0.0)) {
            fprintf(stderr, "tick %d: tank level %g J\n", tick, info.tank_level);
            return 1;
        }
        if (info.tank_level < tank_min) tank_min = info.tank_level;
        saturated_ticks += info.saturated;
        held_back_ticks += info.held_back;
        free_ticks += !info.in_contact;
        for (size_t j = 0; j < n && tick > 0; j++)
            if (fabs(tau[j] - tau_last[j]) > peak_step) peak_step = fabs(tau[j] - tau_last[j]);
        for (size_t j = 0; j < n; j++) tau_last[j] = tau[j];
        if (contact && !info.bounded) {
            fprintf(stderr, "tick %d: the closed chain does not restrain every point\n", tick);
            return 1;
        }
        for (size_t j = 0; j < n; j++)
            if (fabs(tau[j]) > peak_tau) peak_tau = fabs(tau[j]);
        if (info.chosen_points > 0) chosen_ticks++;
        if (tick % 500 == 0) {
            printf("t = %.3f s  tau =", t);
            for (size_t j = 0; j < n; j++) printf(" %+.3f", tau[j]);
            if (info.chosen_points > 0) {
                mp_chosen_point point = {.size = sizeof point};
                char link[64];
                if ((s = mp_get_chosen_point(ctl, 0, &point)) != MP_OK)
                    fail(ctl, "mp_get_chosen_point", s);
                if ((s = mp_link_name(ctl, point.link, link, sizeof link)) != MP_OK)
                    fail(ctl, "mp_link_name", s);
                printf("  %s to post: %.4f m", link, point.distance);
            }
            printf("\n");
        }
    }
    printf("%d ticks, %d with a point near the post, peak |tau| %.3f N m\n", TICKS,
           chosen_ticks, peak_tau);
    printf("peak per-tick |d tau| %.3f N m, tank min %.4f J, %d ticks held back, %d saturated,"
           " %d without contact\n",
           peak_step, tank_min, held_back_ticks, saturated_ticks, free_ticks);
    if ((s = mp_controller_free(ctl)) != MP_OK) fail(NULL, "mp_controller_free", s);
    /* The post starts within the policy's 0.1 m of the arm: a point must have been chosen.
     * The torque-rate limit is 1000 N m/s at 1 ms: 1 N m per tick (plus rounding). */
    return chosen_ticks > 0 && peak_step <= 1.0 + 1e-9 && free_ticks == 500 ? 0 : 1;
}
