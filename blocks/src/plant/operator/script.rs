//! The operator's script: parsing and validation of the YAML step list.
//!
//! Every error is a [`ParamError`] naming the step and field, e.g. `script[2].period`.

use super::pattern::{Pattern, Shape};
use nalgebra::Vector3;
use pa_graph_engine::ParamError;
use serde_yaml::{Mapping, Value};

/// Where a pattern is centred.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Center {
    /// In-plane offset `(u, w)` from the surface point along `(e1, e2)` (m).
    Offset([f64; 2]),
    /// A base-frame point, projected on the current plane (m).
    Point(Vector3<f64>),
}

/// A validated `demonstrate` step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Demonstrate {
    /// The pattern.
    pub pattern: Pattern,
    /// Its centre.
    pub center: Center,
    /// Mean normal force (N).
    pub force: f64,
    /// Amplitude of the force at the pattern frequency (N).
    pub force_amplitude: f64,
    /// End when kappa stays at or above this for `hold_time`.
    pub until_kappa: Option<f64>,
    /// See `until_kappa` (s).
    pub hold_time: f64,
    /// End after this time in any case (s).
    pub max_duration: Option<f64>,
    /// Time to blend from the tool's position at the start into the pattern (s).
    pub blend: f64,
}

/// A validated script step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// Move to the start point of the next `demonstrate` and press.
    Approach {
        /// Index of the `demonstrate` step whose start point is the goal.
        demo: usize,
        /// Peak speed of the move (m/s).
        speed: f64,
        /// Force to reach (N).
        force: f64,
        /// Maximum duration (s).
        duration: f64,
    },
    /// Demonstrate a pattern.
    Demonstrate(Demonstrate),
    /// Hands off.
    LetGo {
        /// Duration (s); infinite when the step ends at `until`.
        duration: f64,
        /// Simulated time at which the step ends (s); infinite when it ends after `duration`.
        until: f64,
    },
    /// Grab the robot with a push and hold it until it yields.
    Grab {
        /// Peak of the push (N).
        force: f64,
        /// Duration of the push (s).
        duration: f64,
        /// The hold ends once the push is over and kappa is at or below this (the robot has
        /// yielded).
        until_kappa: f64,
        /// The hold ends after this time in any case (s).
        max_duration: f64,
        /// Direction of the push (base frame; projected on the plane), or opposite to the
        /// tool's tangential velocity when `None`.
        direction: Option<Vector3<f64>>,
        /// Normal force the hand regulates meanwhile (N).
        press: f64,
    },
    /// Ask the task to pause, hands off.
    Pause {
        /// Duration (s).
        duration: f64,
    },
    /// End the pause request, hands off.
    Resume {
        /// Duration (s).
        duration: f64,
    },
}

impl Step {
    /// True for the steps in which the hand holds the robot.
    pub fn hands_on(&self) -> bool {
        matches!(self, Step::Approach { .. } | Step::Demonstrate(_) | Step::Grab { .. })
    }
}

/// The step names, as written after `do:`.
pub const STEP_NAMES: [&str; 6] = ["approach", "demonstrate", "let_go", "grab", "pause", "resume"];

/// Reads the fields of one step, remembering which were used.
struct Fields<'a> {
    i: usize,
    kind: &'static str,
    map: &'a Mapping,
    known: Vec<&'static str>,
}

impl<'a> Fields<'a> {
    fn name(&self, field: &str) -> String {
        format!("script[{}].{field}", self.i)
    }

    fn err(&self, field: &str, msg: impl Into<String>) -> ParamError {
        ParamError::new(&self.name(field), msg)
    }

    fn get(&mut self, field: &'static str) -> Option<&'a Value> {
        self.known.push(field);
        self.map.get(field)
    }

    fn num(&mut self, field: &'static str) -> Result<Option<f64>, ParamError> {
        match self.get(field) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => match v.as_f64() {
                Some(x) if x.is_finite() => Ok(Some(x)),
                _ => Err(self.err(field, format!("must be a finite number, got {}", show(v)))),
            },
        }
    }

    fn required(&mut self, field: &'static str) -> Result<f64, ParamError> {
        self.num(field)?.ok_or_else(|| self.err(field, format!("`{}` needs `{field}`", self.kind)))
    }

    fn positive(&mut self, field: &'static str, default: Option<f64>) -> Result<f64, ParamError> {
        let v = match default {
            Some(d) => self.num(field)?.unwrap_or(d),
            None => self.required(field)?,
        };
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be > 0, got {v}")))
        }
    }

    fn non_negative(&mut self, field: &'static str, default: f64) -> Result<f64, ParamError> {
        let v = self.num(field)?.unwrap_or(default);
        if v >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(field, format!("must be >= 0, got {v}")))
        }
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<Option<[f64; N]>, ParamError> {
        let v = match self.get(field) {
            None | Some(Value::Null) => return Ok(None),
            Some(v) => v,
        };
        let bad = || self.err(field, format!("must be a list of {N} finite numbers, got {}", show(v)));
        let seq = v.as_sequence().ok_or_else(bad)?;
        if seq.len() != N {
            return Err(bad());
        }
        let mut out = [0.0; N];
        for (o, x) in out.iter_mut().zip(seq) {
            *o = x.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
        }
        Ok(Some(out))
    }

    /// Rejects fields that were not read.
    fn finish(self) -> Result<(), ParamError> {
        for k in self.map.keys() {
            let key = k.as_str().unwrap_or("");
            if key != "do" && !self.known.contains(&key) {
                let name = if key.is_empty() { format!("script[{}]", self.i) } else { self.name(key) };
                return Err(ParamError::new(
                    &name,
                    format!(
                        "unknown field {} for `{}`; expected one of: {}",
                        show(k),
                        self.kind,
                        self.known.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
}

fn show(v: &Value) -> String {
    serde_yaml::to_string(v).map(|s| s.trim().replace('\n', " ")).unwrap_or_else(|_| "?".into())
}

/// The pattern's size: a number (both sizes) or a list `[a, b]`.
fn size(f: &mut Fields, shape: Shape) -> Result<(f64, f64), ParamError> {
    let v = f.get("size").ok_or_else(|| f.err("size", "`demonstrate` needs `size` (m): a number or [a, b]"))?;
    let (a, b) = match v {
        Value::Sequence(s) if s.len() == 2 => match (s[0].as_f64(), s[1].as_f64()) {
            (Some(a), Some(b)) => (a, b),
            _ => return Err(f.err("size", format!("must be a number or a list [a, b] of numbers, got {}", show(v)))),
        },
        _ => match v.as_f64() {
            Some(a) => (a, a),
            None => return Err(f.err("size", format!("must be a number or a list [a, b] of numbers, got {}", show(v)))),
        },
    };
    if !(a.is_finite() && b.is_finite() && a > 0.0 && b > 0.0) {
        return Err(f.err("size", format!("sizes must be finite and > 0, got {}", show(v))));
    }
    if shape == Shape::Circle && a != b {
        return Err(f.err("size", "a circle has one radius; use `pattern: ellipse` for two half-axes"));
    }
    Ok((a, b))
}

fn demonstrate(f: &mut Fields) -> Result<Demonstrate, ParamError> {
    let shape = match f.get("pattern") {
        None => return Err(f.err("pattern", "`demonstrate` needs `pattern`: circle, figure8 or ellipse")),
        Some(v) => v.as_str().and_then(Shape::parse).ok_or_else(|| {
            f.err("pattern", format!("unknown pattern {}; expected circle, figure8 or ellipse", show(v)))
        })?,
    };
    let (a, b) = size(f, shape)?;
    let period = f.positive("period", None)?;
    let center = match (f.array::<3>("center")?, f.array::<2>("offset")?) {
        (Some(_), Some(_)) => return Err(f.err("center", "give `center` or `offset`, not both")),
        (Some(c), None) => Center::Point(Vector3::from(c)),
        (None, Some(o)) => Center::Offset(o),
        (None, None) => Center::Offset([0.0, 0.0]),
    };
    let force = f.required("force")?;
    if force <= 0.0 {
        return Err(f.err("force", format!("must be > 0, got {force}")));
    }
    let force_amplitude = f.non_negative("force_amplitude", 0.0)?;
    if force_amplitude > force {
        return Err(f.err("force_amplitude", format!("must not exceed `force` ({force} N), got {force_amplitude}")));
    }
    let until_kappa = f.num("until_kappa")?;
    if let Some(k) = until_kappa {
        if !(k > 0.0 && k <= 1.0) {
            return Err(f.err("until_kappa", format!("must lie in (0, 1], got {k}")));
        }
    }
    let hold_time = f.non_negative("hold_time", 1.0)?;
    let max_duration = f.num("max_duration")?;
    if let Some(d) = max_duration {
        if d <= 0.0 {
            return Err(f.err("max_duration", format!("must be > 0, got {d}")));
        }
    }
    if until_kappa.is_none() && max_duration.is_none() {
        return Err(f.err("max_duration", "`demonstrate` needs `until_kappa` or `max_duration` (or both) to end"));
    }
    let blend = f.non_negative("blend", 0.5 * period)?;
    Ok(Demonstrate {
        pattern: Pattern { shape, a, b, omega: std::f64::consts::TAU / period },
        center,
        force,
        force_amplitude,
        until_kappa,
        hold_time,
        max_duration,
        blend,
    })
}

/// Parses and validates a script (the `script` parameter of the operator).
pub fn parse(values: &[Value]) -> Result<Vec<Step>, ParamError> {
    // First pass: the kinds, to look ahead (approach -> next demonstrate, grab -> its force).
    let mut kinds = Vec::with_capacity(values.len());
    for (i, v) in values.iter().enumerate() {
        let map = v.as_mapping().ok_or_else(|| {
            ParamError::new(&format!("script[{i}]"), format!("each step is a mapping with `do:`, got {}", show(v)))
        })?;
        let kind = match map.get("do") {
            None => return Err(ParamError::new(&format!("script[{i}].do"), "missing `do:` (what the person does)")),
            Some(d) => d.as_str().and_then(|s| STEP_NAMES.iter().find(|n| **n == s)).ok_or_else(|| {
                ParamError::new(
                    &format!("script[{i}].do"),
                    format!("unknown step {}; expected one of: {}", show(d), STEP_NAMES.join(", ")),
                )
            })?,
        };
        kinds.push((*kind, map));
    }
    let mut demos: Vec<Option<Demonstrate>> = vec![None; values.len()];
    for (i, &(kind, map)) in kinds.iter().enumerate() {
        if kind == "demonstrate" {
            let mut f = Fields { i, kind: "demonstrate", map, known: Vec::new() };
            demos[i] = Some(demonstrate(&mut f)?);
            f.finish()?;
        }
    }
    let next_demo = |i: usize| (i + 1..values.len()).find_map(|j| demos[j].map(|d| (j, d)));
    let mut steps = Vec::with_capacity(values.len());
    for (i, &(kind, map)) in kinds.iter().enumerate() {
        let mut f = Fields { i, kind, map, known: Vec::new() };
        let step = match kind {
            "approach" => {
                let (demo, d) = next_demo(i).ok_or_else(|| {
                    ParamError::new(
                        &format!("script[{i}]"),
                        "`approach` goes to the start point of a following `demonstrate` step; add one after it",
                    )
                })?;
                Step::Approach {
                    demo,
                    speed: f.positive("speed", Some(0.05))?,
                    force: f.positive("force", Some(d.force))?,
                    duration: f.positive("duration", Some(10.0))?,
                }
            }
            "demonstrate" => Step::Demonstrate(demos[i].unwrap_or_else(|| unreachable!())),
            "let_go" => {
                let until = f.num("until")?;
                let duration = if until.is_some() { f.num("duration")? } else { Some(f.positive("duration", None)?) };
                if let Some(d) = duration.filter(|d| !(d.is_finite() && *d > 0.0)) {
                    return Err(f.err("duration", format!("must be a finite number > 0, got {d}")));
                }
                if let Some(u) = until.filter(|u| !u.is_finite() || *u < 0.0) {
                    return Err(f.err("until", format!("must be a finite time >= 0 s, got {u}")));
                }
                Step::LetGo { duration: duration.unwrap_or(f64::INFINITY), until: until.unwrap_or(f64::INFINITY) }
            }
            "grab" => {
                let direction = match f.array::<3>("direction")? {
                    None => None,
                    Some(d) => {
                        let d = Vector3::from(d);
                        if d.norm() < 1e-9 {
                            return Err(f.err("direction", "must be a non-zero vector"));
                        }
                        Some(d.normalize())
                    }
                };
                let press_default = next_demo(i).map(|(_, d)| d.force).unwrap_or(0.0);
                let duration = f.positive("duration", Some(0.3))?;
                let until_kappa = f.non_negative("until_kappa", 0.1)?;
                if until_kappa > 1.0 {
                    return Err(f.err("until_kappa", format!("must lie in [0, 1], got {until_kappa}")));
                }
                let max_duration = f.positive("max_duration", Some(duration.max(3.0)))?;
                if max_duration < duration {
                    return Err(f.err(
                        "max_duration",
                        format!("must be at least `duration` ({duration} s), got {max_duration}"),
                    ));
                }
                Step::Grab {
                    force: f.non_negative("force", 30.0)?,
                    duration,
                    until_kappa,
                    max_duration,
                    direction,
                    press: f.non_negative("press", press_default)?,
                }
            }
            "pause" => {
                if kinds.get(i + 1).map(|k| k.0) != Some("resume") {
                    return Err(ParamError::new(
                        &format!("script[{i}]"),
                        "a `pause` step must be followed by a `resume` step (the pause lasts `duration`)",
                    ));
                }
                Step::Pause { duration: f.positive("duration", None)? }
            }
            "resume" => Step::Resume { duration: f.non_negative("duration", 0.0)? },
            _ => unreachable!(),
        };
        if kind != "demonstrate" {
            f.finish()?;
        }
        steps.push(step);
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(yaml: &str) -> Result<Vec<Step>, ParamError> {
        let v: Vec<Value> = serde_yaml::from_str(yaml).unwrap();
        parse(&v)
    }

    fn err_param(yaml: &str) -> String {
        let e = parse_str(yaml).err().unwrap();
        eprintln!("{e}");
        e.param.unwrap_or_default()
    }

    const GOOD: &str = "
- do: approach
- do: demonstrate
  pattern: circle
  size: 0.1
  period: 2
  force: 10
  force_amplitude: 2
  until_kappa: 0.95
  hold_time: 2
  max_duration: 40
- do: let_go
  duration: 5
- do: grab
- do: demonstrate
  pattern: figure8
  size: [0.12, 0.06]
  period: 3
  center: [0.5, 0.1, 0.0]
  force: 8
  max_duration: 20
- do: pause
  duration: 10
- do: resume
";

    #[test]
    fn let_go_ends_after_a_duration_or_at_a_time() {
        let s = parse_str("- {do: let_go, until: 42.5}\n- {do: let_go, duration: 3, until: 50}\n").unwrap();
        assert_eq!(s[0], Step::LetGo { duration: f64::INFINITY, until: 42.5 });
        assert_eq!(s[1], Step::LetGo { duration: 3.0, until: 50.0 });
    }

    #[test]
    fn parses_a_full_script_with_defaults() {
        let s = parse_str(GOOD).unwrap();
        assert_eq!(s.len(), 7);
        assert_eq!(s[0], Step::Approach { demo: 1, speed: 0.05, force: 10.0, duration: 10.0 });
        match s[1] {
            Step::Demonstrate(d) => {
                assert_eq!(d.pattern.shape, Shape::Circle);
                assert_eq!((d.pattern.a, d.pattern.b), (0.1, 0.1));
                assert!((d.pattern.omega - std::f64::consts::PI).abs() < 1e-15);
                assert_eq!(d.center, Center::Offset([0.0, 0.0]));
                assert_eq!((d.until_kappa, d.hold_time, d.max_duration, d.blend), (Some(0.95), 2.0, Some(40.0), 1.0));
            }
            _ => panic!(),
        }
        assert_eq!(
            s[3],
            Step::Grab { force: 30.0, duration: 0.3, until_kappa: 0.1, max_duration: 3.0, direction: None, press: 8.0 }
        );
        match s[4] {
            Step::Demonstrate(d) => assert_eq!(d.center, Center::Point(Vector3::new(0.5, 0.1, 0.0))),
            _ => panic!(),
        }
        assert_eq!(s[6], Step::Resume { duration: 0.0 });
    }

    #[test]
    fn errors_name_the_step_and_field() {
        let demo = |extra: &str| {
            format!("- do: demonstrate\n  pattern: circle\n  size: 0.1\n  period: 2\n  force: 10\n  max_duration: 5\n{extra}")
        };
        assert_eq!(err_param(&demo("").replace("circle", "square")), "script[0].pattern");
        assert_eq!(err_param(&demo("").replace("period: 2", "period: -1")), "script[0].period");
        assert_eq!(err_param(&demo("").replace("period: 2", "period: fast")), "script[0].period");
        assert_eq!(err_param(&demo("").replace("size: 0.1", "size: [0.1, 0.2]")), "script[0].size");
        assert_eq!(err_param(&demo("").replace("size: 0.1", "size: -0.1")), "script[0].size");
        assert_eq!(err_param(&demo("  perod: 3\n")), "script[0].perod");
        assert_eq!(err_param(&demo("  until_kappa: 1.5\n")), "script[0].until_kappa");
        assert_eq!(err_param(&demo("  force_amplitude: 20\n")), "script[0].force_amplitude");
        assert_eq!(err_param(&demo("  center: [0, 0, 0]\n  offset: [0, 0]\n")), "script[0].center");
        assert_eq!(err_param(&demo("  offset: [0, 0, 0]\n")), "script[0].offset");
        assert_eq!(err_param(&demo("").replace("  max_duration: 5\n", "")), "script[0].max_duration");
        assert_eq!(err_param(&demo("").replace("  force: 10\n", "")), "script[0].force");
        assert_eq!(err_param("- do: let_go\n  duration: 0\n"), "script[0].duration");
        assert_eq!(err_param("- do: let_go\n"), "script[0].duration");
        assert_eq!(err_param("- do: let_go\n  until: -1\n"), "script[0].until");
        assert_eq!(err_param("- do: dance\n"), "script[0].do");
        assert_eq!(err_param("- duration: 1\n"), "script[0].do");
        assert_eq!(err_param("- 3\n"), "script[0]");
        assert_eq!(err_param("- do: approach\n"), "script[0]");
        assert_eq!(err_param("- do: pause\n  duration: 1\n- do: let_go\n  duration: 1\n"), "script[0]");
        assert_eq!(err_param(&format!("{}- do: grab\n  direction: [0, 0, 0]\n", demo(""))), "script[1].direction");
        assert_eq!(err_param("- {do: grab, until_kappa: 1.5}\n"), "script[0].until_kappa");
        assert_eq!(err_param("- {do: grab, duration: 0.5, max_duration: 0.4}\n"), "script[0].max_duration");
    }
}
