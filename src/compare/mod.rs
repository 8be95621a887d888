//! Commanded versus simulated path: contour errors, error budget, statistics.
