//! Estimation blocks.

use pa_graph_engine::Registry;

pub mod automation_level;
pub mod normal_estimator;
pub mod plane_coordinates;
pub mod plane_fit_normal;
pub mod rotation;
pub mod task_rotation;

/// Registers the estimation blocks.
pub fn register(r: &mut Registry) {
    r.add::<automation_level::AutomationLevelBlock>();
    r.add::<normal_estimator::NormalEstimatorBlock>();
    r.add::<plane_coordinates::PlaneCoordinatesBlock>();
    r.add::<plane_fit_normal::PlaneFitNormalBlock>();
    r.add::<task_rotation::TaskRotationBlock>();
}
