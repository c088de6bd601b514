//! Link and obstacle shapes on parry3d, distances, and the rule that turns nearest points into virtual end-points
