//! Time integration of ordinary differential equations: adaptive explicit and
//! implicit Runge–Kutta methods with dense output and event location.
