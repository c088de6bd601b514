#![doc = include_str!("../README.md")]
// The doc comments here are also the C header's (cbindgen copies them): units are written
// `[m]`, `[rad]` as in the rest of the project, unescaped so that the header reads
// cleanly; rustdoc would take them for links.
#![allow(rustdoc::broken_intra_doc_links)]

mod access;
mod controller;
mod ffi;
mod status;
mod tick;

pub use access::{
    mp_chosen_point, mp_command_info, mp_damping, mp_dof, mp_get_chosen_point, mp_get_command_info,
    mp_get_obstacle_pose, mp_joint_name, mp_joint_stiffness, mp_link_name, mp_near_position_limit,
    mp_obstacle_count, mp_obstacle_name, mp_saturation, mp_scenario_q, mp_target_stiffness,
    mp_version,
};
pub use controller::{
    mp_controller, mp_controller_free, mp_controller_from_file, mp_controller_from_toml,
    mp_last_error, mp_last_error_length, mp_options, mp_options_default,
};
pub use status::mp_status;
pub use tick::{
    MP_ROTATION_TOLERANCE, mp_apply, mp_reset_selection, mp_restart, mp_set_contact,
    mp_set_measured_force, mp_set_obstacle_pose, mp_set_period, mp_step, obstacle_pose,
};
