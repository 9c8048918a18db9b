//! Faults to inject into a diagram (issue #11): each block passes its input `u` through to `y`
//! and corrupts it the way a real sensor or link fails, during time intervals. Put one on any
//! wire (an F/T sensor's output, a pose estimate) to test that the loop recovers or stops safely.
//!
//! Every fault block takes `type`/`width` (the signal's port type, default `f64`, see
//! [`crate::math::signal_type`]); the interval ones take `intervals: [[from, to], ...]` (s,
//! `from <= t < to`).

pub mod bias_drift;
pub mod clip;
pub mod delay_ticks;
pub mod dropout;
pub mod intervals;
pub mod spike;
pub mod stuck;

use pa_graph_engine::Registry;

/// Registers every fault block.
pub fn register(r: &mut Registry) {
    r.add::<bias_drift::BiasDrift>();
    r.add::<clip::Clip>();
    r.add::<delay_ticks::DelayTicks>();
    r.add::<dropout::Dropout>();
    r.add::<spike::Spike>();
    r.add::<stuck::Stuck>();
}

#[cfg(test)]
pub(crate) mod testing {
    //! The fault blocks' test helpers.
    pub use crate::math::signal_type::testing::{blamed, yaml};
}
