//! Generic math and signal blocks, one per file.
//!
//! Sources: [`constant`], [`step`], [`sine`], [`noise`]. Element-wise
//! arithmetic: [`gain`], [`unit_convert`] (a gain between declared units), [`sum`], [`product`], [`saturation`], [`norm`].
//! Dynamics: [`delay`] (z^-1), [`integrator`], [`lowpass`], [`derivative`].
//! Wiring: [`mux`], [`demux`].
//!
//! Port names: one input `u`, several `u0, u1, ...`; one output `y`, several
//! `y0, y1, ...`. Blocks on signals of any width take their port type from
//! the `type`/`width` parameters by the one rule of [`signal_type`].

use pa_graph_engine::Registry;

pub mod constant;
pub mod delay;
pub mod demux;
pub mod derivative;
#[cfg(test)]
mod diagram_tests;
pub mod gain;
pub mod integrator;
pub mod lowpass;
pub mod mux;
pub mod noise;
pub mod norm;
pub mod product;
pub mod saturation;
pub mod signal_type;
pub mod sine;
pub mod step;
pub mod sum;
pub mod unit_convert;

/// Registers the math blocks.
pub fn register(r: &mut Registry) {
    r.add::<constant::Constant>();
    r.add::<delay::Delay>();
    r.add::<demux::Demux>();
    r.add::<derivative::DerivativeBlock>();
    r.add::<gain::Gain>();
    r.add::<integrator::IntegratorBlock>();
    r.add::<lowpass::LowpassBlock>();
    r.add::<mux::Mux>();
    r.add::<noise::Noise>();
    r.add::<norm::Norm>();
    r.add::<product::Product>();
    r.add::<saturation::Saturation>();
    r.add::<sine::SineBlock>();
    r.add::<step::Step>();
    r.add::<sum::Sum>();
    r.add::<unit_convert::UnitConvert>();
}
