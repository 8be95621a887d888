//! Structural dynamics of the flexible deposition mechanism (Okabe, COBEM 2011) and its
//! refinement with N elements per beam. Knows nothing of G-code or firmware. SI units.

pub mod actuator;
