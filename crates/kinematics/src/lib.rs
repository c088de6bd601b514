//! URDF robot models, kinematic chains, forward kinematics and Jacobians of any link point
