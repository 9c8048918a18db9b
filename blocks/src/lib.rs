//! # pa-graph block library
//!
//! One block per file, grouped by role:
//! - [`math`]: generic signal blocks (constant, gain, sum, delay, filters...);
//! - [`learning`]: oscillators, frequency extraction, periodic DMP, force RBF;
//! - [`estimation`]: surface normal, automation level, task rotation;
//! - [`control`]: hybrid force/position controller, energy tank, observer, supervisor;
//! - [`plant`]: robot arm, contact surface, force/torque sensor, simulated person;
//! - [`io`]: signals read from files (an MCAP topic).
//! - [`faults`]: dropout, spike, delay, stuck, clip, bias drift, to inject into any wire.
//!
//! Each block keeps the paper's math in a pure core (a plain struct with no
//! engine types) and a thin [`pa_graph_engine::Block`] wrapper.

pub mod control;
pub mod estimation;
pub mod faults;
pub mod io;
pub mod learning;
pub mod math;
pub mod plant;

use pa_graph_engine::Registry;

/// A registry holding every block kind of this library.
pub fn registry() -> Registry {
    let mut r = Registry::new();
    math::register(&mut r);
    learning::register(&mut r);
    estimation::register(&mut r);
    control::register(&mut r);
    plant::register(&mut r);
    io::register(&mut r);
    faults::register(&mut r);
    r
}
