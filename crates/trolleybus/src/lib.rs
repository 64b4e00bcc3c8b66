//! The ŠKODA 21 Tr low-floor trolleybus: the 29-body multibody model on `mbs` and
//! the 7-DOF parameters for `linear7`, derived from one vehicle data set.
