/*
 * hostile.c: calls a careless or hostile caller makes, each of which must return its
 * error code (never crash, never write an output). Run plain and under AddressSanitizer
 * and UndefinedBehaviorSanitizer by crates/capi/run-tests.
 *
 *     hostile SCENARIO
 */
#include <math.h>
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
    expect_message(NULL, "line");
    mp_options options = mp_options_default();
    options.method = "fastest";
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_INVALID);
    expect_message(NULL, "fastest");
    options = mp_options_default();
    options.size = 3;
    EXPECT(mp_controller_from_file(argv[1], &options, &ctl), MP_ERR_INVALID);
    if (ctl != NULL) {
        fprintf(stderr, "a failed constructor left a handle\n");
        failures++;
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

    /* Accessors: wrong lengths, versioned structs of a bad size, out of range. */
    double k[32 * 32];
    EXPECT(mp_joint_stiffness(ctl, k, n * n - 1), MP_ERR_LENGTH);
    EXPECT(mp_joint_stiffness(ctl, NULL, n * n), MP_ERR_NULL);
    mp_command_info info = {0};
    EXPECT(mp_get_command_info(ctl, &info), MP_ERR_INVALID);
    info.size = sizeof info;
    EXPECT(mp_get_command_info(ctl, &info), MP_OK);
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
