//! Time-series analysis.
