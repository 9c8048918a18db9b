//! `surface`: the planar contact surface, rotated about an axis through the known point `p_t`
//! on a schedule (the paper's Fig. 1 and Section III: abrupt 40 degree rotation, gradual rotation);
//! the schedule also translates the plane and changes its material (fault injection, issue #11).
//!
//! # Model
//! The surface is the plane through `point` (`p_t`) with inward unit normal `n(t) = R(t) n_0`
//! (inward: the direction in which the tool presses, docs/fig2-wiring.md). Each schedule entry i
//! is a rotation about a fixed axis `a_i` (base frame, through `p_t`) by `s_i(t) theta_i`, where
//! - abrupt `{at, axis, angle_deg}`: `s_i(t) = 0` for `t < at`, `1` for `t >= at`;
//! - gradual `{from, to, axis, angle_deg}`: `s_i(t) = clamp((t - from) / (to - from), 0, 1)`,
//!   i.e. the angle grows linearly in time.
//!
//! The rotations compose in schedule order, each about its axis fixed in the base frame:
//! `R(t) = R_N(t) ... R_2(t) R_1(t)`. Since every axis passes through `p_t`, `p_t` stays on the
//! plane. `angle` is the angle of the composite rotation
//! `R(t)` (rad, in [0, pi]); for a single-axis schedule it is the scheduled angle so far.
//!
//! An entry may instead (or as well) carry, with the same `at` or `from`/`to` timing `s_i(t)`:
//! - `translate: [x, y, z]` (m, base frame): the plane and `p_t` move by `s_i(t) d_i`,
//!   `point(t) = p_t + sum_i s_i(t) d_i` (the rotation axes move with `p_t`, the normal does not
//!   change); without translations `point` is constant;
//! - any of `stiffness`, `damping`, `friction`, `v_eps`: the material value goes from what it
//!   was before the entry to the new one, `m(t) = m_prev + s_i(t) (m_i - m_prev)` (entries
//!   applied in order), e.g. a wet patch (less friction) or a softer pad.
//!
//! An entry gives a rotation (`axis` and `angle_deg`), a translation, a material change, or
//! several of them; an entry with none is refused.
//!
//! The contact law itself (penalty spring-damper with regularised Coulomb friction) is
//! integrated by the `robot` block from `normal`, `point` and `material`.
//!
//! # Ports
//! No inputs. Outputs depend on time only.
//!
//! | port | dir | type | unit | meaning |
//! |---|---|---|---|---|
//! | `normal` | out | `vec3` | 1 | inward unit normal, current |
//! | `point` | out | `vec3` | m | `p_t` (translated as scheduled), a point of the plane on every rotation axis |
//! | `material` | out | `vector[4]` | | `[stiffness N/m, damping N s/m, friction 1, v_eps m/s]` |
//! | `angle` | out | `f64` | rad | angle of the total rotation so far |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `point` | [0, 0, 0] | m | `p_t` |
//! | `normal` | [0, 0, -1] | 1 | inward normal at t = 0 (normalised; must be non-zero) |
//! | `stiffness` | 20000 | N/m | penalty stiffness, > 0 |
//! | `damping` | 100 | N s/m | penalty damping, >= 0 |
//! | `friction` | 0.2 | 1 | Coulomb coefficient, >= 0 |
//! | `v_eps` | 0.01 | m/s | friction regularisation velocity, > 0 |
//! | `schedule` | [] | | list of rotations, translations and material changes, see above (`axis` normalised, non-zero) |
//!
//! ```yaml
//! surface:
//!   kind: surface
//!   params:
//!     point: [0.5, 0.0, 0.2]
//!     schedule:
//!       - {at: 60, axis: [1, 0, 0], angle_deg: 40}             # abrupt
//!       - {from: 20, to: 40, axis: [0, 1, 0], angle_deg: 30}   # gradual
//!       - {from: 70, to: 71, translate: [0, 0, 0.01]}          # raised by 1 cm over 1 s
//!       - {at: 80, friction: 0.5, stiffness: 40000}            # another material from 80 s
//! ```

use nalgebra::{Unit, UnitQuaternion, Vector3};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use serde::{Deserialize, Serialize};

/// One entry of the schedule, as written in the diagram: either `at` (abrupt) or `from` and
/// `to` (gradual); a rotation (`axis` and `angle_deg`), a translation, material values, or
/// several of them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScheduleEntry {
    /// Time of an abrupt change (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at: Option<f64>,
    /// Start of a gradual change (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// End of a gradual change (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    /// Rotation axis, base frame, through `point` (normalised).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<[f64; 3]>,
    /// Rotation angle (degrees, right-hand rule about `axis`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    /// Translation of the plane and of `point` (m, base frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub translate: Option<[f64; 3]>,
    /// New penalty stiffness (N/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// New penalty damping (N s/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// New Coulomb friction coefficient.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// New friction regularisation velocity (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_eps: Option<f64>,
}

/// A validated translation or material change, with the timing of a [`ScheduledRotation`].
#[derive(Clone, Debug, PartialEq)]
pub struct ScheduledChange {
    /// Start time (s).
    pub t0: f64,
    /// End time (s), `>= t0`.
    pub t1: f64,
    /// Translation (m), zero if none.
    pub translate: Option<Vector3<f64>>,
    /// New `[stiffness, damping, friction, v_eps]`, `None` where unchanged.
    pub material: [Option<f64>; 4],
}

impl ScheduledChange {
    /// Fraction `s(t)` of the change done at time `t`.
    pub fn fraction(&self, t: f64) -> f64 {
        fraction(self.t0, self.t1, t)
    }
}

/// `s(t)`: 0 before `t0`, 1 from `t1` on, linear between.
fn fraction(t0: f64, t1: f64, t: f64) -> f64 {
    if t >= t1 {
        1.0
    } else if t < t0 {
        0.0
    } else {
        (t - t0) / (t1 - t0)
    }
}

/// A validated rotation: about `axis` by `angle` (rad), ramped from `t0` to `t1` (`t0 == t1`
/// for an abrupt one).
#[derive(Clone, Debug, PartialEq)]
pub struct ScheduledRotation {
    /// Start time (s).
    pub t0: f64,
    /// End time (s), `>= t0`.
    pub t1: f64,
    /// Unit axis, base frame.
    pub axis: Unit<Vector3<f64>>,
    /// Full angle (rad).
    pub angle: f64,
}

impl ScheduledRotation {
    /// Fraction `s(t)` of the rotation done at time `t`.
    pub fn fraction(&self, t: f64) -> f64 {
        fraction(self.t0, self.t1, t)
    }
}

/// Validates entry number `i` of the schedule: its rotation and its other changes.
pub fn from_entry(
    i: usize,
    e: &ScheduleEntry,
) -> Result<(Option<ScheduledRotation>, Option<ScheduledChange>), ParamError> {
    let name = |f: &str| format!("schedule[{i}].{f}");
    let (t0, t1) = match (e.at, e.from, e.to) {
        (Some(at), None, None) => {
            check::finite(&name("at"), at)?;
            (at, at)
        }
        (None, Some(from), Some(to)) => {
            check::finite(&name("from"), from)?;
            check::finite(&name("to"), to)?;
            if from >= to {
                return Err(ParamError::new(&name("to"), format!("must be later than `from` ({from} s), got {to} s")));
            }
            (from, to)
        }
        _ => {
            return Err(ParamError::new(
                &format!("schedule[{i}]"),
                "give either `at` (abrupt change) or both `from` and `to` (gradual change)",
            ))
        }
    };
    let rotation = match (e.axis, e.angle_deg) {
        (None, None) => None,
        (Some(axis), Some(angle_deg)) => {
            check::all_finite(&name("axis"), &axis)?;
            let axis = Unit::try_new(Vector3::from(axis), 1e-9)
                .ok_or_else(|| ParamError::new(&name("axis"), "must be a non-zero vector"))?;
            check::finite(&name("angle_deg"), angle_deg)?;
            Some(ScheduledRotation { t0, t1, axis, angle: angle_deg.to_radians() })
        }
        (Some(_), None) => return Err(ParamError::new(&name("angle_deg"), "a rotation needs `angle_deg` with `axis`")),
        (None, Some(_)) => return Err(ParamError::new(&name("axis"), "a rotation needs `axis` with `angle_deg`")),
    };
    if let Some(d) = &e.translate {
        check::all_finite(&name("translate"), d)?;
    }
    let material = [e.stiffness, e.damping, e.friction, e.v_eps];
    for (k, v) in ["stiffness", "damping", "friction", "v_eps"].iter().zip(&material) {
        if let Some(v) = v {
            check_material(&name(k), k, *v)?;
        }
    }
    let change = (e.translate.is_some() || material.iter().any(Option::is_some)).then(|| ScheduledChange {
        t0,
        t1,
        translate: e.translate.map(Vector3::from),
        material,
    });
    if rotation.is_none() && change.is_none() {
        return Err(ParamError::new(
            &format!("schedule[{i}]"),
            "changes nothing: give a rotation (`axis`, `angle_deg`), `translate`, or a material value \
             (`stiffness`, `damping`, `friction`, `v_eps`)",
        ));
    }
    Ok((rotation, change))
}

/// Checks material value `which` (named `name` in the error): stiffness and `v_eps` > 0, the
/// others >= 0.
fn check_material(name: &str, which: &str, v: f64) -> Result<f64, ParamError> {
    match which {
        "stiffness" | "v_eps" => check::positive(name, v),
        _ => check::non_negative(name, v),
    }
}

/// The pure core: the plane's pose as a function of time.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// `p_t` (m).
    pub point: Vector3<f64>,
    /// Inward unit normal at t = 0.
    pub normal0: Unit<Vector3<f64>>,
    /// Rotations, in composition order.
    pub schedule: Vec<ScheduledRotation>,
    /// Translations and material changes, in order.
    pub changes: Vec<ScheduledChange>,
    /// `[stiffness, damping, friction, v_eps]` at t = 0.
    pub material0: [f64; 4],
}

impl Surface {
    /// `R(t) = R_N(t) ... R_1(t)`.
    pub fn rotation(&self, t: f64) -> UnitQuaternion<f64> {
        self.schedule.iter().fold(UnitQuaternion::identity(), |q, r| {
            UnitQuaternion::from_axis_angle(&r.axis, r.angle * r.fraction(t)) * q
        })
    }

    /// Inward unit normal at time `t`.
    pub fn normal(&self, t: f64) -> Vector3<f64> {
        self.rotation(t) * self.normal0.into_inner()
    }

    /// `point(t) = p_t + sum_i s_i(t) d_i`.
    pub fn point(&self, t: f64) -> Vector3<f64> {
        let mut p = self.point;
        for c in &self.changes {
            if let Some(d) = &c.translate {
                p += d * c.fraction(t);
            }
        }
        p
    }

    /// `[stiffness, damping, friction, v_eps]` at time `t`.
    pub fn material(&self, t: f64) -> [f64; 4] {
        let mut m = self.material0;
        for c in &self.changes {
            let s = c.fraction(t);
            for (m, new) in m.iter_mut().zip(&c.material) {
                if let Some(new) = new {
                    *m = if s >= 1.0 { *new } else { *m + s * (new - *m) };
                }
            }
        }
        m
    }
}

params! {
    /// Parameters of [`SurfaceBlock`].
    pub struct SurfaceParams {
        /// `p_t`: a point of the plane through which every rotation axis passes.
        point: [f64; 3] = [0.0, 0.0, 0.0], "m";
        /// Inward unit normal at t = 0 (the direction the tool presses; normalised).
        normal: [f64; 3] = [0.0, 0.0, -1.0], "1";
        /// Penalty contact stiffness.
        stiffness: f64 = 20000.0, "N/m";
        /// Penalty contact damping.
        damping: f64 = 100.0, "N s/m";
        /// Coulomb friction coefficient.
        friction: f64 = 0.2, "1";
        /// Friction regularisation velocity.
        v_eps: f64 = 0.01, "m/s";
        /// Changes: `{at, ...}` (abrupt) or `{from, to, ...}` (gradual), each a rotation
        /// (`axis`, `angle_deg`; composed in order), a `translate` or material values.
        schedule: Vec<ScheduleEntry> = Vec::new(), "s, 1, deg, m, material units";
    }
}

/// `surface` block (ports in the module docs).
pub struct SurfaceBlock {
    core: Surface,
}

impl BlockKind for SurfaceBlock {
    const KIND: &'static str = "surface";
    const SUMMARY: &'static str = "planar contact surface rotated about an axis through p_t on a schedule";
    type Params = SurfaceParams;

    fn build(p: SurfaceParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::all_finite("point", &p.point)?;
        check::all_finite("normal", &p.normal)?;
        let normal0 = Unit::try_new(Vector3::from(p.normal), 1e-9)
            .ok_or_else(|| ParamError::new("normal", "must be a non-zero vector"))?;
        check::positive("stiffness", p.stiffness)?;
        check::non_negative("damping", p.damping)?;
        check::non_negative("friction", p.friction)?;
        check::positive("v_eps", p.v_eps)?;
        let (mut schedule, mut changes) = (Vec::new(), Vec::new());
        for (i, e) in p.schedule.iter().enumerate() {
            let (r, c) = from_entry(i, e)?;
            schedule.extend(r);
            changes.extend(c);
        }
        let material0 = [p.stiffness, p.damping, p.friction, p.v_eps];
        Ok(Self { core: Surface { point: Vector3::from(p.point), normal0, schedule, changes, material0 } })
    }
}

const NORMAL: usize = 0;
const POINT: usize = 1;
const MATERIAL: usize = 2;
const ANGLE: usize = 3;

impl Block for SurfaceBlock {
    fn inputs(&self) -> Vec<InputPort> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("normal", PortType::Vec3, "1", "inward unit normal (pressing direction)"),
            OutputPort::new(
                "point",
                PortType::Vec3,
                "m",
                "p_t (translated as scheduled), on the plane and on every rotation axis",
            ),
            OutputPort::new("material", PortType::Vector(4), "", "[stiffness N/m, damping N s/m, friction, v_eps m/s]"),
            OutputPort::new("angle", PortType::F64, "rad", "angle of the total rotation so far"),
        ]
    }

    fn output(&mut self, tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        let q = self.core.rotation(tick.t);
        y.set_vec3(NORMAL, &(q * self.core.normal0.into_inner()));
        y.set_vec3(POINT, &self.core.point(tick.t));
        y.set_slice(MATERIAL, &self.core.material(tick.t));
        y.set_f64(ANGLE, q.angle());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pa_graph_engine::Harness;

    fn rot(at: Option<f64>, from_to: Option<(f64, f64)>, axis: [f64; 3], angle_deg: f64) -> ScheduleEntry {
        ScheduleEntry {
            at,
            from: from_to.map(|x| x.0),
            to: from_to.map(|x| x.1),
            axis: Some(axis),
            angle_deg: Some(angle_deg),
            ..Default::default()
        }
    }

    /// Analytic rotation matrices about x and y, applied to a vector.
    fn rx(th: f64, v: Vector3<f64>) -> Vector3<f64> {
        let (s, c) = th.sin_cos();
        Vector3::new(v.x, c * v.y - s * v.z, s * v.y + c * v.z)
    }
    fn ry(th: f64, v: Vector3<f64>) -> Vector3<f64> {
        let (s, c) = th.sin_cos();
        Vector3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
    }

    fn harness(schedule: Vec<ScheduleEntry>) -> Harness {
        Harness::with_params::<SurfaceBlock>(
            SurfaceParams { point: [0.5, 0.1, 0.2], schedule, ..Default::default() },
            0.01,
        )
    }

    /// Runs to time `t` (s, a multiple of 0.01) and returns the outputs there.
    fn at(h: &mut Harness, t: f64) -> (Vector3<f64>, f64) {
        while h.time() < t - 1e-9 {
            h.tick();
        }
        h.output();
        (h.vec3("normal"), h.f64("angle"))
    }

    #[test]
    fn constant_outputs_without_schedule() {
        let mut h = harness(vec![]);
        h.run(10);
        assert_eq!(h.vec3("normal"), Vector3::new(0.0, 0.0, -1.0));
        assert_eq!(h.vec3("point"), Vector3::new(0.5, 0.1, 0.2));
        assert_eq!(h.get("material"), &[20000.0, 100.0, 0.2, 0.01]);
        assert_eq!(h.f64("angle"), 0.0);
    }

    #[test]
    fn abrupt_rotation_about_x() {
        let mut h = harness(vec![rot(Some(0.5), None, [2.0, 0.0, 0.0], 40.0)]);
        let n0 = Vector3::new(0.0, 0.0, -1.0);
        let (n, a) = at(&mut h, 0.49);
        assert_eq!((n, a), (n0, 0.0));
        let (n, a) = at(&mut h, 0.5);
        let th = 40f64.to_radians();
        // R_x(40 deg) (0, 0, -1) = (0, sin 40, -cos 40).
        assert!((n - Vector3::new(0.0, th.sin(), -th.cos())).norm() < 1e-12, "{n}");
        assert!((n - rx(th, n0)).norm() < 1e-12);
        assert!((a - th).abs() < 1e-12);
        let (n2, _) = at(&mut h, 2.0);
        assert_eq!(n, n2);
        assert_eq!(h.vec3("point"), Vector3::new(0.5, 0.1, 0.2));
    }

    #[test]
    fn gradual_rotation_about_y_is_linear_in_time() {
        let mut h = harness(vec![rot(None, Some((0.2, 0.6)), [0.0, 1.0, 0.0], 30.0)]);
        let n0 = Vector3::new(0.0, 0.0, -1.0);
        for &(t, frac) in &[(0.1, 0.0), (0.2, 0.0), (0.3, 0.25), (0.4, 0.5), (0.5, 0.75), (0.6, 1.0), (0.9, 1.0)] {
            let (n, a) = at(&mut h, t);
            let th = 30f64.to_radians() * frac;
            // R_y(th) (0, 0, -1) = (-sin th, 0, -cos th).
            assert!((n - Vector3::new(-th.sin(), 0.0, -th.cos())).norm() < 1e-12, "t {t}: {n}");
            assert!((n - ry(th, n0)).norm() < 1e-12);
            assert!((a - th).abs() < 1e-9, "t {t}: angle {a} vs {th}");
        }
    }

    #[test]
    fn rotations_compose_in_schedule_order() {
        let (a, b) = (30f64.to_radians(), 40f64.to_radians());
        let n0 = Vector3::new(0.0, 0.0, -1.0);
        // First about y, then about x: n = R_x R_y n0.
        let mut h =
            harness(vec![rot(Some(0.1), None, [0.0, 1.0, 0.0], 30.0), rot(Some(0.2), None, [1.0, 0.0, 0.0], 40.0)]);
        let (n, _) = at(&mut h, 0.15);
        assert!((n - ry(a, n0)).norm() < 1e-12);
        let (n, ang) = at(&mut h, 0.3);
        let expected = rx(b, ry(a, n0));
        assert!((n - expected).norm() < 1e-12, "{n} vs {expected}");
        // The other order gives a different normal: order matters and is respected.
        assert!((n - ry(a, rx(b, n0))).norm() > 1e-2);
        // Angle of the composite: cos(ang/2) = cos(a/2) cos(b/2) for perpendicular axes.
        assert!(((ang / 2.0).cos() - (a / 2.0).cos() * (b / 2.0).cos()).abs() < 1e-12);
        // The normal stays unit.
        assert!((n.norm() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_schedules() {
        let ctx = BuildCtx::new(0.01, ".");
        let bad = |schedule: Vec<ScheduleEntry>| {
            SurfaceBlock::build(SurfaceParams { schedule, ..Default::default() }, &ctx).err().unwrap().param.unwrap()
        };
        assert_eq!(bad(vec![rot(Some(1.0), None, [0.0, 0.0, 0.0], 10.0)]), "schedule[0].axis");
        assert_eq!(
            bad(vec![rot(Some(1.0), None, [1.0, 0.0, 0.0], 1.0), rot(None, Some((3.0, 2.0)), [1.0, 0.0, 0.0], 1.0)]),
            "schedule[1].to"
        );
        assert_eq!(bad(vec![rot(Some(1.0), None, [1.0, 0.0, 0.0], f64::INFINITY)]), "schedule[0].angle_deg");
        assert_eq!(bad(vec![rot(Some(f64::NAN), None, [1.0, 0.0, 0.0], 1.0)]), "schedule[0].at");
        assert_eq!(bad(vec![rot(None, None, [1.0, 0.0, 0.0], 1.0)]), "schedule[0]");
        assert_eq!(bad(vec![rot(Some(1.0), Some((0.0, 2.0)), [1.0, 0.0, 0.0], 1.0)]), "schedule[0]");
        let e = SurfaceBlock::build(SurfaceParams { normal: [0.0; 3], ..Default::default() }, &ctx).err().unwrap();
        assert_eq!(e.param.as_deref(), Some("normal"));
        let e = SurfaceBlock::build(SurfaceParams { v_eps: 0.0, ..Default::default() }, &ctx).err().unwrap();
        assert_eq!(e.param.as_deref(), Some("v_eps"));
    }

    /// A plane raised by 1 cm over [0.2, 0.6) s, then another material (friction, stiffness)
    /// from 0.5 s, and a softer pad ramped in over [0.6, 1.0): `point` and `material` follow
    /// the schedule, the normal does not change.
    #[test]
    fn translation_and_material_changes() {
        let lift =
            ScheduleEntry { from: Some(0.2), to: Some(0.6), translate: Some([0.0, 0.0, 0.01]), ..Default::default() };
        let wet = ScheduleEntry { at: Some(0.5), friction: Some(0.05), stiffness: Some(40000.0), ..Default::default() };
        let soft = ScheduleEntry { from: Some(0.6), to: Some(1.0), stiffness: Some(10000.0), ..Default::default() };
        let mut h = harness(vec![lift, wet, soft]);
        let p0 = Vector3::new(0.5, 0.1, 0.2);
        for &(t, dz, k, mu) in &[
            (0.1, 0.0, 20000.0, 0.2),
            (0.3, 0.0025, 20000.0, 0.2),
            (0.49, 0.00725, 20000.0, 0.2),
            (0.5, 0.0075, 40000.0, 0.05),
            (0.8, 0.01, 25000.0, 0.05),
            (1.0, 0.01, 10000.0, 0.05),
            (1.5, 0.01, 10000.0, 0.05),
        ] {
            let (n, a) = at(&mut h, t);
            assert_eq!((n, a), (Vector3::new(0.0, 0.0, -1.0), 0.0), "t {t}: no rotation");
            assert!((h.vec3("point") - (p0 + Vector3::new(0.0, 0.0, dz))).norm() < 1e-12, "t {t}: {}", h.vec3("point"));
            let m = h.get("material").to_vec();
            assert!((m[0] - k).abs() < 1e-6 && m[2] == mu && m[1] == 100.0 && m[3] == 0.01, "t {t}: {m:?}");
        }
    }

    #[test]
    fn rejects_entries_that_change_nothing_or_bad_materials() {
        let ctx = BuildCtx::new(0.01, ".");
        let bad = |e: ScheduleEntry| {
            SurfaceBlock::build(SurfaceParams { schedule: vec![e], ..Default::default() }, &ctx).err().unwrap()
        };
        let e = bad(ScheduleEntry { at: Some(1.0), ..Default::default() });
        assert_eq!(e.param.as_deref(), Some("schedule[0]"));
        assert!(e.message.contains("changes nothing"), "{e}");
        let e = bad(ScheduleEntry { at: Some(1.0), axis: Some([1.0, 0.0, 0.0]), ..Default::default() });
        assert_eq!(e.param.as_deref(), Some("schedule[0].angle_deg"));
        let e = bad(ScheduleEntry { at: Some(1.0), stiffness: Some(0.0), ..Default::default() });
        assert_eq!(e.param.as_deref(), Some("schedule[0].stiffness"));
        let e = bad(ScheduleEntry { at: Some(1.0), friction: Some(-0.1), ..Default::default() });
        assert_eq!(e.param.as_deref(), Some("schedule[0].friction"));
        let e = bad(ScheduleEntry { at: Some(1.0), translate: Some([0.0, f64::NAN, 0.0]), ..Default::default() });
        assert_eq!(e.param.as_deref(), Some("schedule[0].translate"));
    }

    #[test]
    fn schedule_parses_from_yaml() {
        let p: SurfaceParams = serde_yaml::from_str(
            "schedule:\n  - {at: 60, axis: [1, 0, 0], angle_deg: 40}\n  - {from: 20, to: 40, axis: [0, 1, 0], angle_deg: 30}\n",
        )
        .unwrap();
        assert_eq!(p.schedule[0].at, Some(60.0));
        assert_eq!(p.schedule[1].to, Some(40.0));
        assert!(serde_yaml::from_str::<SurfaceParams>("schedule: [{at: 1, axis: [1,0,0], angle: 4}]").is_err());
        let p: SurfaceParams =
            serde_yaml::from_str("schedule: [{at: 3, translate: [0, 0, 0.01], friction: 0.4}]").unwrap();
        assert_eq!((p.schedule[0].translate, p.schedule[0].friction), (Some([0.0, 0.0, 0.01]), Some(0.4)));
    }
}
