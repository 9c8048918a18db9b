//! Control blocks: the hybrid force/position controller with its energy tank, the
//! momentum observer that estimates the person's force, and the pause supervisor.

pub mod energy_tank;
pub mod hybrid;
pub mod impedance;
pub mod momentum_observer;
pub mod task_supervisor;

use pa_graph_engine::Registry;

/// Registers the control blocks.
pub fn register(r: &mut Registry) {
    r.add::<hybrid::HybridController>();
    r.add::<impedance::ImpedanceController>();
    r.add::<energy_tank::EnergyTank>();
    r.add::<momentum_observer::MomentumObserverBlock>();
    r.add::<task_supervisor::TaskSupervisorBlock>();
}
