//! Plant blocks: the robot arm, the contact surface, the force/torque sensor
//! and the simulated person.

pub mod dynamics;
pub mod ft_sensor;
pub mod operator;
pub mod point_mass;
pub mod reach;
pub mod robot;
pub mod surface;
pub mod urdf_source;

use pa_graph_engine::Registry;

/// Registers the plant blocks.
pub fn register(r: &mut Registry) {
    r.add::<robot::Robot>();
    r.add::<point_mass::PointMass>();
    r.add::<surface::SurfaceBlock>();
    r.add::<ft_sensor::FtSensorBlock>();
    r.add::<operator::OperatorBlock>();
}
