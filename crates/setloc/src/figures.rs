//! Figures (plotters).
