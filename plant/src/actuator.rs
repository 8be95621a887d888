//! Stepper/leadscrew actuator: step events to nut position (closed-form second-order response).
