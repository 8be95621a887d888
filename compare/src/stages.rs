//! Containers naming the four simulated stages and the four error-budget terms.

use serde::Serialize;

/// One value per simulated stage, in data-flow order.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Stages<T> {
    /// Firmware trajectory (after look-ahead, junction deviation, arc chords).
    pub planned: T,
    /// Quantised step positions.
    pub stepped: T,
    /// Leadscrew nut after the actuator dynamics.
    pub nut: T,
    /// Deposition head after structural deflection.
    pub head: T,
}

/// One value per error-budget term (time-synchronous stage differences).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Budget<T> {
    /// planned − commanded.
    pub planner: T,
    /// stepped − planned.
    pub quantisation: T,
    /// nut − stepped.
    pub actuator: T,
    /// head − nut.
    pub structure: T,
}

impl<T> Stages<T> {
    pub fn from_fn(mut f: impl FnMut() -> T) -> Self {
        Stages {
            planned: f(),
            stepped: f(),
            nut: f(),
            head: f(),
        }
    }

    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> Stages<U> {
        Stages {
            planned: f(&self.planned),
            stepped: f(&self.stepped),
            nut: f(&self.nut),
            head: f(&self.head),
        }
    }

    /// The stages with their JSON names, in data-flow order.
    pub fn named(&self) -> [(&'static str, &T); 4] {
        [
            ("planned", &self.planned),
            ("stepped", &self.stepped),
            ("nut", &self.nut),
            ("head", &self.head),
        ]
    }

    pub fn zip_mut<U>(&mut self, other: &Stages<U>, mut f: impl FnMut(&mut T, &U)) {
        f(&mut self.planned, &other.planned);
        f(&mut self.stepped, &other.stepped);
        f(&mut self.nut, &other.nut);
        f(&mut self.head, &other.head);
    }
}

impl<T> Budget<T> {
    pub fn from_fn(mut f: impl FnMut() -> T) -> Self {
        Budget {
            planner: f(),
            quantisation: f(),
            actuator: f(),
            structure: f(),
        }
    }

    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> Budget<U> {
        Budget {
            planner: f(&self.planner),
            quantisation: f(&self.quantisation),
            actuator: f(&self.actuator),
            structure: f(&self.structure),
        }
    }

    /// The terms with their JSON names, in data-flow order.
    pub fn named(&self) -> [(&'static str, &T); 4] {
        [
            ("planner", &self.planner),
            ("quantisation", &self.quantisation),
            ("actuator", &self.actuator),
            ("structure", &self.structure),
        ]
    }

    pub fn zip_mut<U>(&mut self, other: &Budget<U>, mut f: impl FnMut(&mut T, &U)) {
        f(&mut self.planner, &other.planner);
        f(&mut self.quantisation, &other.quantisation);
        f(&mut self.actuator, &other.actuator);
        f(&mut self.structure, &other.structure);
    }
}
