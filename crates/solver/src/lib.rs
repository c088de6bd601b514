//! Joint stiffness for multi-point compliance: the paper's weighted least squares, baselines, and the exact closed-chain variant
