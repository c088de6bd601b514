//! Rigid-body dynamics of a kinematic chain closed by a compliant task object, the stiffness controller and integrators
