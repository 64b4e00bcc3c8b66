//! Metrics of sampled time histories: extremes, decay, RMS and differences.
//!
//! Knows only time series; nothing about vehicles or models.
