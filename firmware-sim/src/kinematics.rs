//! Cartesian kinematics over X, Y, Z, E: one motor per axis, motor position = axis position.

use gcode::Position;

/// Number of motor axes (X, Y, Z, E).
pub const AXIS_COUNT: usize = 4;

/// One value per axis, indexed by [`Axis::index`]: `[x, y, z, e]`.
pub type PerAxis<T> = [T; AXIS_COUNT];

/// A motor axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    X = 0,
    Y = 1,
    Z = 2,
    E = 3,
}

impl Axis {
    /// All axes in index order.
    pub const ALL: [Axis; AXIS_COUNT] = [Axis::X, Axis::Y, Axis::Z, Axis::E];

    /// Index into a [`PerAxis`] array.
    #[inline(always)]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// G-code letter: "X", "Y", "Z", "E".
    pub const fn letter(self) -> &'static str {
        match self {
            Axis::X => "X",
            Axis::Y => "Y",
            Axis::Z => "Z",
            Axis::E => "E",
        }
    }

    /// Lower-case name: "x", "y", "z", "e".
    pub const fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::E => "e",
        }
    }
}

/// A G-code position as a per-axis array, mm.
#[inline]
pub fn position_to_array(p: &Position) -> PerAxis<f64> {
    [p.x_mm, p.y_mm, p.z_mm, p.e_mm]
}

/// Euclidean length of the X/Y/Z part of a displacement, mm.
#[inline]
pub fn xyz_length_mm(delta: &PerAxis<f64>) -> f64 {
    crate::math::sqrt(delta[0] * delta[0] + delta[1] * delta[1] + delta[2] * delta[2])
}

/// The distance a block is planned over, and the unit vector per mm of it.
///
/// As in Marlin and grbl, a move's length is its X/Y/Z length when it has one (E follows along
/// at its ratio) and the |E| displacement for an extruder-only move. Returns `None` for a
/// move shorter than `1e-9` mm on every axis.
pub fn move_geometry(delta: &PerAxis<f64>) -> Option<(f64, PerAxis<f64>)> {
    let xyz = xyz_length_mm(delta);
    let distance = if xyz > 1e-9 { xyz } else { delta[3].abs() };
    if distance <= 1e-9 {
        return None;
    }
    let inv = 1.0 / distance;
    Some((
        distance,
        [
            delta[0] * inv,
            delta[1] * inv,
            delta[2] * inv,
            delta[3] * inv,
        ],
    ))
}
