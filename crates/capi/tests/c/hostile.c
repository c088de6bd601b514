/*
 * hostile.c: calls a careless or hostile caller makes, each of which must return its
 * error code (never crash, never write an output). Run plain and under AddressSanitizer
 * and UndefinedBehaviorSanitizer by crates/capi/run-tests.
 *
 *     hostile SCENARIO
 */
#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "multipoint.h"

static int failures = 0, checks = 0;

#define EXPECT(call, want)                                                              \
    do {                                                                                \
        mp_status got_ = (call);                                                        \
        checks++;                                                                       \
        if (got_ != (want)) {                                                           \
            fprintf(stderr, "line %d: %s gave %d, expected %s\n", __LINE__, #call,      \
                    (int)got_, #want);                                                  \
            failures++;                                                                 \
        }                                                                               \
    } while (0)

/* The message of the last failure on ctl must mention `word`. */
static void expect_message(const mp_controller *ctl, const char *word) {
    char message[1024];
    mp_last_error(ctl, message, sizeof message);
    if (!strstr(message, word)) {
        fprintf(stderr, "message '%s' does not mention '%s'\n", message, word);
        failures++;
    }
}

int main(int argc, char **argv) {
    if (argc != 2) return 2;
    mp_controller *ctl = NULL;
    /* Constructors: NULL arguments, a missing file, bad TOML, an unknown method. */
    EXPECT(mp_controller_from_file(NULL, NULL, &ctl), MP_ERR_NULL);
    EXPECT(mp_controller_from_file(argv[1], NULL, NULL), MP_ERR_NULL);
    EXPECT(mp_controller_from_file("no/such/scenario.toml", NULL, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "no/such/scenario.toml");
    EXPECT(mp_controller_from_toml("[robot]\nurdf = 3\n", NULL, NULL, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "<toml>:2: [robot] urdf"); /* the file, line and field */
    mp_options options = mp_options_default();
    options.method = "fastest";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_INVALID);
    expect_message(NULL, "fastest");
    options = mp_options_default();
    options.size = 3;
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_INVALID);
    /* A size between the two published versions cuts the command pointer: refused. */
    options.size = offsetof(mp_options, command) + 4;
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_INVALID);
    /* [command] text: bad TOML, an unknown key, a bad word, a range the model refuses. */
    options = mp_options_default();
    options.command = "preset = ";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "options->command");
    options.command = "torque_limmit = 3\n";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "torque_limmit");
    options.command = "preset = \"fast\"\n";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "[command] preset");
    options.command = "torque_limit = [1, 2]\n";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "torque_limit");
    options.command = "tank = true\ntank_fill = 2\n";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_SCENARIO);
    expect_message(NULL, "fill");
    if (ctl != NULL) {
        fprintf(stderr, "a failed constructor left a handle\n");
        failures++;
    }

    /* A caller compiled with the first mp_options (no command field): whatever follows
     * its struct is never read (the garbage pointer would crash, or trip ASan). */
    {
        union {
            mp_options options;
            unsigned char bytes[sizeof(mp_options)];
        } v1;
        memset(v1.bytes, 0, sizeof v1.bytes);
        v1.options = mp_options_default();
        v1.options.size = offsetof(mp_options, command);
        v1.options.command = (const char *)(void *)(unsigned long)1;
        EXPECT(mp_controller_from_file(argv[1], &v1.options, &ctl), MP_OK);
        EXPECT(mp_controller_free(ctl), MP_OK);
        ctl = NULL;
    }

    EXPECT(mp_controller_from_file(argv[1], NULL, &ctl), MP_OK);
    size_t n = 0;
    EXPECT(mp_dof(ctl, &n), MP_OK);
    double q[32], qdot[32] = {0}, tau[32];
    EXPECT(mp_scenario_q(ctl, q, n), MP_OK);
    for (size_t j = 0; j < n; j++) tau[j] = 12345.0;

    /* The tick: NULL buffers, a NULL handle, wrong lengths, NaN and infinity. */
    EXPECT(mp_step(NULL, q, qdot, q, tau, n), MP_ERR_NULL);
    EXPECT(mp_step(ctl, NULL, qdot, q, tau, n), MP_ERR_NULL);
    expect_message(ctl, "q is NULL");
    EXPECT(mp_step(ctl, q, qdot, q, NULL, n), MP_ERR_NULL);
    EXPECT(mp_step(ctl, q, qdot, q, tau, n - 1), MP_ERR_LENGTH);
    expect_message(ctl, "joints");
    EXPECT(mp_step(ctl, q, qdot, q, tau, n + 1), MP_ERR_LENGTH);
    EXPECT(mp_step(ctl, q, qdot, q, tau, 0), MP_ERR_LENGTH);
    qdot[2] = NAN;
    EXPECT(mp_step(ctl, q, qdot, q, tau, n), MP_ERR_NOT_FINITE);
    expect_message(ctl, "qdot[2]");
    qdot[2] = INFINITY;
    EXPECT(mp_apply(ctl, q, qdot, q, tau, n), MP_ERR_NOT_FINITE);
    qdot[2] = 0.0;
    for (size_t j = 0; j < n; j++)
        if (tau[j] != 12345.0) {
            fprintf(stderr, "a failed tick wrote tau[%zu]\n", j);
            failures++;
        }
    /* Misaligned doubles. */
    unsigned char raw[8 * 33];
    EXPECT(mp_step(ctl, (const double *)(void *)(raw + 1), qdot, q, tau, n), MP_ERR_INVALID);
    EXPECT(mp_step(ctl, q, qdot, q, tau, n), MP_OK);

    /* Obstacles: unknown names, NULL name, NaN position, a matrix that is no rotation. */
    double position[3] = {0.3, 0.2, 0.7};
    double scaled[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
    EXPECT(mp_set_obstacle_pose(ctl, "nothing", position, NULL), MP_ERR_UNKNOWN_NAME);
    EXPECT(mp_set_obstacle_pose(ctl, NULL, position, NULL), MP_ERR_NULL);
    size_t obstacles = 0;
    EXPECT(mp_obstacle_count(ctl, &obstacles), MP_OK);
    if (obstacles > 0) {
        char name[64];
        EXPECT(mp_obstacle_name(ctl, 0, name, sizeof name), MP_OK);
        EXPECT(mp_obstacle_name(ctl, 0, name, 2), MP_ERR_TRUNCATED);
        EXPECT(mp_obstacle_name(ctl, obstacles, name, sizeof name), MP_ERR_RANGE);
        EXPECT(mp_obstacle_name(ctl, 0, name, sizeof name), MP_OK);
        EXPECT(mp_set_obstacle_pose(ctl, name, position, scaled), MP_ERR_INVALID);
        position[1] = NAN;
        EXPECT(mp_set_obstacle_pose(ctl, name, position, NULL), MP_ERR_NOT_FINITE);
    }

    /* The real robot's inputs: NULL, wrong lengths, NaN, a period that is no period. */
    double force[4] = {1.0, 2.0, 3.0, 4.0};
    EXPECT(mp_set_contact(NULL, false), MP_ERR_NULL);
    EXPECT(mp_set_measured_force(ctl, NULL, 3), MP_ERR_NULL);
    EXPECT(mp_set_measured_force(ctl, force, 0), MP_ERR_LENGTH);
    EXPECT(mp_set_measured_force(ctl, force, 4), MP_ERR_LENGTH);
    expect_message(ctl, "1 to 3");
    force[1] = NAN;
    EXPECT(mp_set_measured_force(ctl, force, 3), MP_ERR_NOT_FINITE);
    EXPECT(mp_set_period(ctl, NAN), MP_ERR_NOT_FINITE);
    EXPECT(mp_set_period(ctl, INFINITY), MP_ERR_NOT_FINITE);
    EXPECT(mp_set_period(ctl, 0.0), MP_ERR_INVALID);
    EXPECT(mp_set_period(ctl, -1e-3), MP_ERR_INVALID);
    expect_message(ctl, "period");
    EXPECT(mp_restart(NULL), MP_ERR_NULL);
    EXPECT(mp_set_contact(ctl, false), MP_OK);
    EXPECT(mp_set_period(ctl, 1e-3), MP_OK);
    EXPECT(mp_restart(ctl), MP_OK);
    EXPECT(mp_step(ctl, q, qdot, q, tau, n), MP_OK);

    /* Accessors: wrong lengths, versioned structs of a bad size, out of range. */
    double k[32 * 32];
    EXPECT(mp_joint_stiffness(ctl, k, n * n - 1), MP_ERR_LENGTH);
    EXPECT(mp_joint_stiffness(ctl, NULL, n * n), MP_ERR_NULL);
    EXPECT(mp_target_stiffness(ctl, k, n * n + 1), MP_ERR_LENGTH);
    EXPECT(mp_target_stiffness(ctl, NULL, n * n), MP_ERR_NULL);
    double saturation[32];
    bool near[32];
    EXPECT(mp_saturation(ctl, saturation, n + 1), MP_ERR_LENGTH);
    EXPECT(mp_saturation(ctl, NULL, n), MP_ERR_NULL);
    EXPECT(mp_near_position_limit(ctl, near, n - 1), MP_ERR_LENGTH);
    EXPECT(mp_near_position_limit(ctl, NULL, n), MP_ERR_NULL);
    EXPECT(mp_near_position_limit(ctl, near, n), MP_OK);
    mp_command_info info = {0};
    EXPECT(mp_get_command_info(ctl, &info), MP_ERR_INVALID);
    info.size = offsetof(mp_command_info, tank_level) - 1;
    EXPECT(mp_get_command_info(ctl, &info), MP_ERR_INVALID);
    /* A caller of the first version: filled up to compliance_error, nothing beyond. */
    info.size = offsetof(mp_command_info, tank_level);
    info.tank_level = 12345.0;
    info.in_contact = true;
    EXPECT(mp_get_command_info(ctl, &info), MP_OK);
    if (info.size != offsetof(mp_command_info, tank_level) || info.tank_level != 12345.0 ||
        !info.in_contact) {
        fprintf(stderr, "a first-version mp_command_info was written beyond its size\n");
        failures++;
    }
    info.size = sizeof info;
    EXPECT(mp_get_command_info(ctl, &info), MP_OK);
    if (info.size != sizeof info || info.in_contact) {
        fprintf(stderr, "mp_command_info: size %zu, in_contact %d after losing the contact\n",
                info.size, (int)info.in_contact);
        failures++;
    }
    mp_chosen_point point = {.size = sizeof point};
    EXPECT(mp_get_chosen_point(ctl, info.chosen_points, &point), MP_ERR_RANGE);
    char small[4];
    EXPECT(mp_last_error(ctl, small, sizeof small), MP_ERR_TRUNCATED);
    if (small[3] != '\0') {
        fprintf(stderr, "a cut message is not NUL-terminated\n");
        failures++;
    }

    /* Freeing: once is fine, twice is detected, NULL is a no-op. */
    EXPECT(mp_controller_free(ctl), MP_OK);
    EXPECT(mp_controller_free(ctl), MP_ERR_HANDLE);
    EXPECT(mp_controller_free(NULL), MP_OK);

    printf("hostile: %d passed, %d failed\n", checks - failures, failures);
    return failures == 0 ? 0 : 1;
}
