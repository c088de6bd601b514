/*
 * no_alloc.c: counts, from C, every heap allocation the library makes, by linking the
 * static library with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,
 * --wrap=posix_memalign,--wrap=aligned_alloc (Rust's allocator calls these through libc),
 * and checks that after the first tick the loop of examples/c/loop.c (mp_step,
 * mp_apply, mp_set_obstacle_pose and the accessors) allocates nothing.
 *
 *     no_alloc SCENARIO
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>

#include "multipoint.h"

static unsigned long allocations = 0;

void *__real_malloc(size_t size);
void *__real_calloc(size_t count, size_t size);
void *__real_realloc(void *p, size_t size);
int __real_posix_memalign(void **p, size_t alignment, size_t size);
void *__real_aligned_alloc(size_t alignment, size_t size);

void *__wrap_malloc(size_t size) { allocations++; return __real_malloc(size); }
void *__wrap_calloc(size_t count, size_t size) { allocations++; return __real_calloc(count, size); }
void *__wrap_realloc(void *p, size_t size) { allocations++; return __real_realloc(p, size); }
int __wrap_posix_memalign(void **p, size_t alignment, size_t size) {
    allocations++;
    return __real_posix_memalign(p, alignment, size);
}
void *__wrap_aligned_alloc(size_t alignment, size_t size) {
    allocations++;
    return __real_aligned_alloc(alignment, size);
}

int main(int argc, char **argv) {
    if (argc != 2) return 2;
    mp_controller *ctl = NULL;
    unsigned long before = allocations;
    /* Everything a real robot needs on: the robot preset (transition, ramp, tank, URDF
     * torque limits, rate limit, self-motion stiffness), position repulsion, and the
     * contact decided from the measured force. */
    mp_options options = mp_options_default();
    options.command = "preset = \"robot\"\nposition_repulsion = 5\n"
                      "contact_detection = \"wrench\"\ncontact_make = 5\ncontact_lose = 2\n";
    if (mp_controller_from_file(argv[1], &options, &ctl) != MP_OK) return 1;
    /* Loading reads files and builds the model: the counter must see it (the wrap works). */
    unsigned long loading = allocations - before;
    size_t n = 0, obstacles = 0;
    double q_d[32], q[32], qdot[32], tau[32], k[32 * 32], post[3], rotation[9];
    double saturation[32];
    bool near[32];
    char name[64];
    if (mp_dof(ctl, &n) != MP_OK || n > 32) return 1;
    if (mp_scenario_q(ctl, q_d, n) != MP_OK) return 1;
    if (mp_obstacle_count(ctl, &obstacles) != MP_OK) return 1;
    if (obstacles > 0 && (mp_obstacle_name(ctl, 0, name, sizeof name) != MP_OK ||
                          mp_get_obstacle_pose(ctl, 0, post, rotation) != MP_OK))
        return 1;
    unsigned long first = 0, rest = 0, ticks = 0, free_ticks = 0;
    for (int tick = 0; tick < 2000; tick++) {
        double t = 1e-3 * tick;
        unsigned long at = allocations;
        for (size_t j = 0; j < n; j++) {
            q[j] = q_d[j] + 0.01 * sin(t + (double)j);
            qdot[j] = 0.01 * cos(t + (double)j);
        }
        /* A force crossing the thresholds (contact lost and made), a varying period,
         * a restart now and then. */
        double force[3] = {4.0 * (1.0 - cos(t * 9.0)), 0.0, 1.0};
        if (mp_set_measured_force(ctl, force, 3) != MP_OK) return 1;
        if (mp_set_period(ctl, 1e-3 * (1.0 + 0.1 * sin(t * 5.0))) != MP_OK) return 1;
        if (tick % 700 == 699 && mp_restart(ctl) != MP_OK) return 1;
        if (obstacles > 0) {
            post[1] += 3e-5;
            if (mp_set_obstacle_pose(ctl, name, post, rotation) != MP_OK) return 1;
        }
        mp_status s = tick % 4 == 3 ? mp_apply(ctl, q, qdot, q_d, tau, n)
                                    : mp_step(ctl, q, qdot, q_d, tau, n);
        if (s != MP_OK) return 1;
        mp_command_info info = {.size = sizeof info};
        if (mp_get_command_info(ctl, &info) != MP_OK) return 1;
        if (mp_joint_stiffness(ctl, k, n * n) != MP_OK) return 1;
        if (mp_target_stiffness(ctl, k, n * n) != MP_OK) return 1;
        if (mp_saturation(ctl, saturation, n) != MP_OK) return 1;
        if (mp_near_position_limit(ctl, near, n) != MP_OK) return 1;
        free_ticks += !info.in_contact;
        for (size_t i = 0; i < info.chosen_points; i++) {
            mp_chosen_point point = {.size = sizeof point};
            if (mp_get_chosen_point(ctl, i, &point) != MP_OK) return 1;
        }
        if (tick == 0) first = allocations - at;
        else rest += allocations - at;
        ticks++;
    }
    mp_controller_free(ctl);
    printf("allocations: %lu loading, %lu in the first tick, %lu in the %lu ticks after it"
           " (%lu of them without contact)\n",
           loading, first, rest, ticks - 1, free_ticks);
    if (free_ticks == 0 || free_ticks == ticks) {
        printf("no_alloc: 0 passed, 1 failed (the contact never changed: the free-arm path "
               "was not run)\n");
        return 1;
    }
    if (loading == 0) {
        printf("no_alloc: 0 passed, 1 failed (the counter saw no allocation: the wrap is broken)\n");
        return 1;
    }
    printf("no_alloc: %d passed, %d failed\n", rest == 0 ? 1 : 0, rest == 0 ? 0 : 1);
    return rest == 0 ? 0 : 1;
}
