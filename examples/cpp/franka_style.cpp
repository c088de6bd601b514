// franka_style.cpp: the multipoint controller inside a libfranka-shaped torque callback,
// from C++17. libfranka's Robot::control takes a
// std::function<Torques(const RobotState&, Duration)> and calls it at 1 kHz with the
// measured state; here a small mock robot (a unit-inertia double integrator per joint,
// integrated at 1 kHz) stands in for the arm, so the example runs anywhere.
//
// As on a Franka arm, the callback passes the period libfranka measured (mp_set_period)
// and the estimated external wrench O_F_ext_hat_K (its force part, mp_set_measured_force),
// from which the controller decides the contact with hysteresis (contact_detection =
// "wrench" in mp_options.command). The mock's wrench drops at 1 s: the object is gone,
// and the stiffness moves to the free arm's. libfranka refuses a torque rate above
// 1000 N m/s; the "robot" preset keeps the command inside it.
//
//     c++ -std=c++17 franka_style.cpp $(pkg-config --cflags --libs multipoint) -o franka_style
//     ./franka_style robots/scenarios/iiwa14_obstacle.toml
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "multipoint.h"

namespace mock {

constexpr std::size_t kJoints = 7;

// The shapes of libfranka's types (franka::RobotState, franka::Duration,
// franka::Torques), reduced to what a torque controller reads.
struct RobotState {
    std::array<double, kJoints> q{};   // measured joint positions [rad]
    std::array<double, kJoints> dq{};  // measured joint velocities [rad/s]
    std::array<double, 6> O_F_ext_hat_K{};  // estimated external wrench [N, N m]
};
struct Duration {
    double seconds;  // since the last call
    double toSec() const { return seconds; }
};
struct Torques {
    std::array<double, kJoints> tau_J{};  // commanded joint torques [N m]
    bool motion_finished = false;
};

// A mock robot: each joint a unit inertia [kg m^2] pushed by the commanded torque.
class Robot {
public:
    explicit Robot(const std::array<double, kJoints>& q0) { state_.q = q0; }
    void control(const std::function<Torques(const RobotState&, Duration)>& callback) {
        const double dt = 1e-3;
        for (double time = 0.0;; time += dt) {
            // The object pushes back with 10 N along z until it is taken away at 1 s.
            state_.O_F_ext_hat_K = {0.0, 0.0, time < 1.0 ? 10.0 : 0.0, 0.0, 0.0, 0.0};
            Torques t = callback(state_, Duration{dt});
            for (std::size_t j = 0; j < kJoints; j++) {
                state_.dq[j] += dt * t.tau_J[j];  // symplectic Euler
                state_.q[j] += dt * state_.dq[j];
            }
            if (t.motion_finished) return;
        }
    }
    const RobotState& state() const { return state_; }

private:
    RobotState state_;
};

}  // namespace mock

// The C handle in a unique_ptr, errors as exceptions with the library's message.
struct Free {
    void operator()(mp_controller* c) const { mp_controller_free(c); }
};
using Controller = std::unique_ptr<mp_controller, Free>;

static void check(const mp_controller* ctl, mp_status s, const char* call) {
    if (s == MP_OK) return;
    char message[1024];
    mp_last_error(ctl, message, sizeof message);
    throw std::runtime_error(std::string(call) + ": " + message);
}

int main(int argc, char** argv) {
    const char* scenario = argc > 1 ? argv[1] : "robots/scenarios/iiwa14_obstacle.toml";
    try {
        mp_options options = mp_options_default();
        options.method = "paper";
        options.command =
            "preset = \"robot\"\n"
            "contact_detection = \"wrench\"\ncontact_make = 5\ncontact_lose = 2\n";
        mp_controller* raw = nullptr;
        check(nullptr, mp_controller_from_file(scenario, &options, &raw), "load");
        Controller ctl(raw);
        std::size_t n = 0;
        check(ctl.get(), mp_dof(ctl.get(), &n), "mp_dof");
        if (n != mock::kJoints) throw std::runtime_error("the scenario's arm has not 7 joints");
        std::array<double, mock::kJoints> q_d{};
        check(ctl.get(), mp_scenario_q(ctl.get(), q_d.data(), n), "mp_scenario_q");

        // Start 0.05 rad off q_d in every joint: the controller pulls the arm back.
        std::array<double, mock::kJoints> q0 = q_d;
        for (double& x : q0) x += 0.05;
        mock::Robot robot(q0);
        double time = 0.0, peak_step = 0.0;
        std::array<double, mock::kJoints> last{};
        bool first = true, lost = false, failed = false;
        robot.control([&](const mock::RobotState& state, mock::Duration period) -> mock::Torques {
            time += period.toSec();
            mock::Torques out;
            // No allocation and no exception in the 1 kHz path: a failed call commands
            // zero torque and stops the motion.
            mp_status s = mp_set_period(ctl.get(), period.toSec());
            if (s == MP_OK) s = mp_set_measured_force(ctl.get(), state.O_F_ext_hat_K.data(), 3);
            if (s == MP_OK)
                s = mp_step(ctl.get(), state.q.data(), state.dq.data(), q_d.data(),
                            out.tau_J.data(), n);
            mp_command_info info{};
            info.size = sizeof info;
            if (s == MP_OK) s = mp_get_command_info(ctl.get(), &info);
            if (s != MP_OK) {
                out.tau_J.fill(0.0);
                out.motion_finished = failed = true;
                return out;
            }
            for (std::size_t j = 0; j < n && !first; j++)
                peak_step = std::fmax(peak_step, std::fabs(out.tau_J[j] - last[j]));
            last = out.tau_J;
            first = false;
            lost = lost || !info.in_contact;
            out.motion_finished = time >= 5.0;
            return out;
        });
        if (failed) check(ctl.get(), MP_ERR_CONTROL, "the callback");
        // The mock arm has no damping of its own beyond B_j: after 5 s the error must have
        // shrunk well below the initial 0.05 rad (the slowest closed-loop mode of a unit
        // inertia under K_j, B_j decays much faster than 5 s at these gains).
        double worst = 0.0;
        for (std::size_t j = 0; j < n; j++)
            worst = std::fmax(worst, std::fabs(robot.state().q[j] - q_d[j]));
        std::printf("after %.2f s: largest |q - q_d| = %.2e rad (started at 5.0e-02)\n", time,
                    worst);
        std::printf("peak per-tick |d tau| %.3f N m (libfranka: 1 N m), contact lost: %s\n",
                    peak_step, lost ? "yes" : "no");
        // 1000 N m/s over 1 ms ticks, plus rounding.
        return worst < 0.05 && peak_step <= 1.0 + 1e-9 && lost ? 0 : 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "franka_style: %s\n", e.what());
        return 1;
    }
}
