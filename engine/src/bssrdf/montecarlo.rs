//! Monte Carlo photon simulation in a semi-infinite homogeneous medium: the independent ground
//! truth the dipoles are compared with.
