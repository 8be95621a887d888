//! The structure the nuts drive: the flexible mechanism of `plant`, or a rigid one.

use plant::actuator::NutState;

/// Deflection of the head from the nut positions, m (X along the central beam, Y along the
/// lateral beams).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deflection {
    pub x_m: f64,
    pub y_m: f64,
}

/// Anything that turns leadscrew nut motion into head deflection, one fixed time step at a time.
pub trait Structure: Send {
    /// Advance to `t_s` (one step after the previous call) with the nuts in `x`, `y`
    /// (positions in the structure's frame: from lateral beam 1 and from the lateral beams'
    /// node 1, m).
    fn advance(&mut self, t_s: f64, x: &NutState, y: &NutState) -> crate::Result<Deflection>;

    /// Samples at which a contact point lay beyond a beam end and was held at the end.
    fn clamped_samples(&self) -> u64 {
        0
    }
}

/// An infinitely stiff mechanism: the head is where the nuts are.
#[derive(Debug, Default)]
pub struct RigidStructure;

impl Structure for RigidStructure {
    fn advance(&mut self, _t_s: f64, _x: &NutState, _y: &NutState) -> crate::Result<Deflection> {
        Ok(Deflection::default())
    }
}

/// The flexible mechanism of `plant`, integrated at a fixed step.
#[derive(Debug)]
pub struct FlexibleStructure {
    sim: plant::Simulator,
    /// Contact ranges: x along the central beam, y along the lateral beams, m.
    x_max_m: f64,
    y_max_m: f64,
    clamped: u64,
    /// Last plant output (forces, energies), for the trace.
    pub last: plant::StepOutput,
}

impl FlexibleStructure {
    /// Start at rest with the nuts at (`x_m`, `y_m`) in the structure's frame.
    pub fn new(spec: &plant::MechanismSpec, dt_s: f64, x_m: f64, y_m: f64) -> crate::Result<Self> {
        // Positions and forces only: the co-simulation reports no energies.
        let opts = plant::SimOptions {
            energies: false,
            ..plant::SimOptions::default()
        };
        let sim = plant::Simulator::with_options(
            spec,
            dt_s,
            &plant::LeadscrewState::at_rest(x_m, y_m),
            opts,
        )
        .map_err(crate::Error::Plant)?;
        Ok(Self {
            sim,
            x_max_m: spec.central.length_m,
            y_max_m: spec.lateral_1.length_m.min(spec.lateral_2.length_m),
            clamped: 0,
            last: plant::StepOutput::default(),
        })
    }
}

impl Structure for FlexibleStructure {
    fn advance(&mut self, t_s: f64, x: &NutState, y: &NutState) -> crate::Result<Deflection> {
        if t_s <= self.sim.time_s() {
            // The first sample is the initial state at rest.
            return Ok(Deflection::default());
        }
        // A nut ringing past a beam end (homing to 0 with 0 at the beam end) holds the contact
        // at the end bearing: the guide ends there. Such samples are counted and reported.
        let x_m = x.position_m.clamp(0.0, self.x_max_m);
        let y_m = y.position_m.clamp(0.0, self.y_max_m);
        if x_m != x.position_m || y_m != y.position_m {
            self.clamped += 1;
        }
        let input = plant::LeadscrewState {
            x_m,
            vx_m_s: x.velocity_m_s,
            ax_m_s2: x.acceleration_m_s2,
            y_m,
            vy_m_s: y.velocity_m_s,
            ay_m_s2: y.acceleration_m_s2,
        };
        let out = self.sim.step(&input).map_err(crate::Error::Plant)?;
        self.last = out;
        Ok(Deflection {
            x_m: out.head_deformation_x_m,
            y_m: out.head_deformation_y_m,
        })
    }

    fn clamped_samples(&self) -> u64 {
        self.clamped
    }
}
