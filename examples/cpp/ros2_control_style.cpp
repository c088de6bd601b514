// ros2_control_style.cpp: the multipoint controller as a class shaped like a
// ros2_control controller (controller_interface::ControllerInterface): on_configure
// loads the scenario, on_activate reads the state once and holds it as q_d, and
// update(time, period) runs one tick from the state interfaces into the command
// interfaces, passing the period the controller manager measured (mp_set_period: the
// stiffness transition, the tank and the torque-rate limit are rates per second). Each
// activation restarts the command from gravity compensation (mp_restart), as a
// controller that is switched in while the arm is held must. Without ROS (ROS 2 is not
// installed here): the interfaces are plain
// arrays, and main() plays the controller manager at 1 kHz over a mock hardware.
// Built with CMake through the installed package (examples/cpp/CMakeLists.txt):
//
//     find_package(multipoint REQUIRED)
//     target_link_libraries(ros2_control_style multipoint::multipoint)
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "multipoint.h"

// The return type of the lifecycle callbacks and of update().
enum class CallbackReturn { SUCCESS, FAILURE };
enum class ReturnType { OK, ERROR };

// rclcpp::Time and rclcpp::Duration, reduced to seconds.
struct Time {
    double seconds;
};
struct Duration {
    double seconds;
};

// Mock hardware: the loaned state and command interfaces of one arm.
struct Hardware {
    std::vector<double> position, velocity, effort;
};

class MultipointController {
public:
    explicit MultipointController(std::string scenario) : scenario_(std::move(scenario)) {}
    ~MultipointController() { mp_controller_free(ctl_); }
    MultipointController(const MultipointController&) = delete;
    MultipointController& operator=(const MultipointController&) = delete;

    // Load and check everything that allocates: the scenario, the model, the buffers.
    CallbackReturn on_configure() {
        if (mp_controller_from_file(scenario_.c_str(), nullptr, &ctl_) != MP_OK)
            return report(nullptr, "on_configure");
        if (mp_dof(ctl_, &n_) != MP_OK) return report(ctl_, "on_configure");
        q_d_.assign(n_, 0.0);
        return CallbackReturn::SUCCESS;
    }

    // Claim the interfaces; hold the arm where it is.
    CallbackReturn on_activate(Hardware& hw) {
        if (hw.position.size() != n_ || hw.velocity.size() != n_ || hw.effort.size() != n_) {
            std::fprintf(stderr, "on_activate: the hardware has %zu joints, the scenario %zu\n",
                         hw.position.size(), n_);
            return CallbackReturn::FAILURE;
        }
        hw_ = &hw;
        q_d_ = hw.position;
        if (mp_reset_selection(ctl_) != MP_OK) return report(ctl_, "on_activate");
        if (mp_restart(ctl_) != MP_OK) return report(ctl_, "on_activate");
        return CallbackReturn::SUCCESS;
    }

    // The real-time path: no allocation, no exception, no lock.
    ReturnType update(const Time& /*time*/, const Duration& period) {
        mp_status s = mp_set_period(ctl_, period.seconds);
        if (s == MP_OK)
            s = mp_step(ctl_, hw_->position.data(), hw_->velocity.data(), q_d_.data(),
                        hw_->effort.data(), n_);
        if (s != MP_OK) {
            for (double& e : hw_->effort) e = 0.0;
            return ReturnType::ERROR;
        }
        return ReturnType::OK;
    }

    const mp_controller* handle() const { return ctl_; }
    const std::vector<double>& desired() const { return q_d_; }

private:
    CallbackReturn report(const mp_controller* ctl, const char* where) {
        char message[1024];
        mp_last_error(ctl, message, sizeof message);
        std::fprintf(stderr, "%s: %s\n", where, message);
        return CallbackReturn::FAILURE;
    }

    std::string scenario_;
    mp_controller* ctl_ = nullptr;
    std::size_t n_ = 0;
    std::vector<double> q_d_;
    Hardware* hw_ = nullptr;
};

int main(int argc, char** argv) {
    const char* scenario = argc > 1 ? argv[1] : "robots/scenarios/iiwa14_obstacle.toml";
    MultipointController controller(scenario);
    if (controller.on_configure() != CallbackReturn::SUCCESS) return 1;

    // The hardware starts at the scenario's configuration.
    std::size_t n = 0;
    mp_dof(controller.handle(), &n);
    Hardware hw{std::vector<double>(n), std::vector<double>(n, 0.0), std::vector<double>(n)};
    mp_scenario_q(controller.handle(), hw.position.data(), n);
    if (controller.on_activate(hw) != CallbackReturn::SUCCESS) return 1;

    // The controller manager's loop at 1 kHz; the mock hardware is a unit inertia per
    // joint, kicked at t = 0 by a velocity of 0.1 rad/s on every joint.
    for (double& v : hw.velocity) v = 0.1;
    // The period jitters by up to 10 % about 1 ms, as a non-real-time host's does.
    double time = 0.0;
    for (int tick = 0; tick < 3000; tick++) {
        const double dt = 1e-3 * (1.0 + 0.1 * std::sin(0.37 * tick));
        time += dt;
        if (controller.update(Time{time}, Duration{dt}) != ReturnType::OK) {
            char message[1024];
            mp_last_error(controller.handle(), message, sizeof message);
            std::fprintf(stderr, "update failed at tick %d: %s\n", tick, message);
            return 1;
        }
        for (std::size_t j = 0; j < n; j++) {
            hw.velocity[j] += dt * hw.effort[j];
            hw.position[j] += dt * hw.velocity[j];
        }
    }
    double worst = 0.0, speed = 0.0;
    for (std::size_t j = 0; j < n; j++) {
        worst = std::fmax(worst, std::fabs(hw.position[j] - controller.desired()[j]));
        speed = std::fmax(speed, std::fabs(hw.velocity[j]));
    }
    std::printf("after %.3f s: largest |q - q_d| = %.2e rad, largest |qdot| = %.2e rad/s\n", time,
                worst, speed);
    // The kick's energy is damped by B_j: the arm must be slower than it was kicked.
    return speed < 0.1 ? 0 : 1;
}
