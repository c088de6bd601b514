//! Virtual end-points and the virtual arms that split the closed chain at each point (Tsuji et al., section 2)
