//! The reference kinds in one table (METHOD.md 2.1, `reference/` for r_d(t)): each kind's name,
//! its default shape, and its numeric parameters — key, label with unit, and how it is
//! checked. Validation and the window's reference editor both read it.

use super::validate::{Validator, err};
use super::{ReferenceSpec, Weave};

/// How one reference parameter is checked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParamRule {
    /// Any finite number.
    Finite,
    /// Finite and > 0.
    Positive,
    /// Finite and ≠ 0 (a periodic reference's angular rate).
    NonZero,
}

/// One numeric parameter of a reference kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RefParam {
    /// Its key under `tasks[i].reference` (`center[0]`, `radius`, …).
    pub key: &'static str,
    /// Its label with unit, for editors.
    pub label: &'static str,
    pub rule: ParamRule,
}

const fn param(key: &'static str, label: &'static str, rule: ParamRule) -> RefParam {
    RefParam { key, label, rule }
}

use ParamRule::{Finite, NonZero, Positive};

const CIRCLE: [RefParam; 5] = [
    param("center[0]", "centre x (m)", Finite),
    param("center[1]", "centre y (m)", Finite),
    param("radius", "radius (m)", Positive),
    param("angular_rate", "rate (rad/s)", NonZero),
    param("phase", "phase (rad)", Finite),
];
const LEMNISCATE: [RefParam; 5] = [
    param("center[0]", "centre x (m)", Finite),
    param("center[1]", "centre y (m)", Finite),
    param("amplitude", "amplitude (m)", Positive),
    param("angular_rate", "rate (rad/s)", NonZero),
    param("phase", "phase (rad)", Finite),
];
const SINUSOID: [RefParam; 6] = [
    param("start[0]", "start x (m)", Finite),
    param("start[1]", "start y (m)", Finite),
    param("heading", "heading (rad)", Finite),
    param("speed", "speed (m/s)", Positive),
    param("amplitude", "amplitude (m)", Finite),
    param("wavelength", "wavelength (m)", Positive),
];
const LINE: [RefParam; 4] = [
    param("start[0]", "start x (m)", Finite),
    param("start[1]", "start y (m)", Finite),
    param("heading", "heading (rad)", Finite),
    param("speed", "speed (m/s)", Positive),
];

impl ReferenceSpec {
    /// The kinds' names, in the order of [`ReferenceSpec::kind`] (as the TOML's `kind`).
    pub const KINDS: [&'static str; 4] = ["circle", "lemniscate", "sinusoid", "line"];

    /// Which of [`ReferenceSpec::KINDS`] this is.
    pub fn kind(&self) -> usize {
        match self {
            ReferenceSpec::Circle { .. } => 0,
            ReferenceSpec::Lemniscate { .. } => 1,
            ReferenceSpec::Sinusoid { .. } => 2,
            ReferenceSpec::Line { .. } => 3,
        }
    }

    /// The point the shape is placed by: a periodic kind's centre, a line's or sinusoid's start.
    pub fn anchor(&self) -> [f64; 2] {
        match self {
            ReferenceSpec::Circle { center, .. } | ReferenceSpec::Lemniscate { center, .. } => {
                *center
            }
            ReferenceSpec::Sinusoid { start, .. } | ReferenceSpec::Line { start, .. } => *start,
        }
    }

    /// Kind `kind` (an index of [`ReferenceSpec::KINDS`]; past the end: a line) in its default
    /// shape, placed at `anchor`.
    pub fn default_of(kind: usize, anchor: [f64; 2]) -> ReferenceSpec {
        match kind {
            0 => ReferenceSpec::Circle {
                center: anchor,
                radius: 2.5,
                angular_rate: 0.2,
                phase: 0.0,
                weave: None,
            },
            1 => ReferenceSpec::Lemniscate {
                center: anchor,
                amplitude: 3.0,
                angular_rate: 0.15,
                phase: 0.0,
            },
            2 => ReferenceSpec::Sinusoid {
                start: anchor,
                heading: 0.0,
                speed: 0.5,
                amplitude: 0.5,
                wavelength: 4.0,
            },
            _ => ReferenceSpec::Line {
                start: anchor,
                heading: 0.0,
                speed: 0.5,
            },
        }
    }

    /// Every numeric parameter of this kind (the circle's optional weave aside), in the table's
    /// order, for editing.
    pub fn params_mut(&mut self) -> Vec<(RefParam, &mut f64)> {
        let (table, values): (&[RefParam], Vec<&mut f64>) = match self {
            ReferenceSpec::Circle {
                center,
                radius,
                angular_rate,
                phase,
                ..
            } => {
                let [cx, cy] = center;
                (&CIRCLE, vec![cx, cy, radius, angular_rate, phase])
            }
            ReferenceSpec::Lemniscate {
                center,
                amplitude,
                angular_rate,
                phase,
            } => {
                let [cx, cy] = center;
                (&LEMNISCATE, vec![cx, cy, amplitude, angular_rate, phase])
            }
            ReferenceSpec::Sinusoid {
                start,
                heading,
                speed,
                amplitude,
                wavelength,
            } => {
                let [sx, sy] = start;
                (
                    &SINUSOID,
                    vec![sx, sy, heading, speed, amplitude, wavelength],
                )
            }
            ReferenceSpec::Line {
                start,
                heading,
                speed,
            } => {
                let [sx, sy] = start;
                (&LINE, vec![sx, sy, heading, speed])
            }
        };
        table.iter().copied().zip(values).collect()
    }

    /// Each parameter checked by its rule, and the circle's weave (`f`: the field path).
    pub(crate) fn validate(&self, v: &mut Validator, f: &str) {
        let mut copy = self.clone();
        for (p, x) in copy.params_mut() {
            let key = format!("{f}.{}", p.key);
            match p.rule {
                ParamRule::Finite => {
                    v.finite(&key, *x);
                }
                ParamRule::Positive => v.pos(&key, *x),
                ParamRule::NonZero => {
                    if v.finite(&key, *x) && *x == 0.0 {
                        v.fail(err(&key, 0, "must not be 0"));
                    }
                }
            }
        }
        if let ReferenceSpec::Circle {
            radius,
            weave: Some(w),
            ..
        } = self
        {
            check_weave(v, f, w, *radius);
        }
    }
}

/// The weave: finite amplitude and start, positive period, amplitude below the radius.
fn check_weave(v: &mut Validator, f: &str, w: &Weave, radius: f64) {
    v.finite(&format!("{f}.weave.amplitude"), w.amplitude);
    v.finite(&format!("{f}.weave.start"), w.start);
    v.pos(&format!("{f}.weave.period"), w.period);
    if w.amplitude.abs() >= radius {
        v.fail(err(
            &format!("{f}.weave.amplitude"),
            w.amplitude,
            "must be smaller than the radius",
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every kind's default is valid, round-trips through its kind index and anchor, and lists
    /// as many parameters as its table.
    #[test]
    fn each_kind_has_a_valid_default_and_its_table() {
        for (k, name) in ReferenceSpec::KINDS.iter().enumerate() {
            let mut spec = ReferenceSpec::default_of(k, [1.0, -2.0]);
            assert_eq!(spec.kind(), k, "{name}");
            assert_eq!(spec.anchor(), [1.0, -2.0], "{name}");
            let mut v = Validator::default();
            spec.validate(&mut v, "r");
            assert!(v.finish().is_ok(), "{name}");
            let n = spec.params_mut().len();
            assert!((4..=6).contains(&n), "{name}: {n}");
        }
    }

    /// A zero rate, a negative speed and a NaN centre are each refused naming the key.
    #[test]
    fn each_rule_refuses_naming_the_key() {
        for (k, key, value, says) in [
            (0, "angular_rate", 0.0, "must not be 0"),
            (3, "speed", -1.0, "greater than 0"),
            (1, "center[1]", f64::NAN, "finite"),
        ] {
            let mut spec = ReferenceSpec::default_of(k, [0.0, 0.0]);
            for (p, x) in spec.params_mut() {
                if p.key == key {
                    *x = value;
                }
            }
            let mut v = Validator::default();
            spec.validate(&mut v, "tasks[0].reference");
            let e = v.finish().expect_err("refused").to_string();
            assert!(
                e.contains(&format!("tasks[0].reference.{key}")) && e.contains(says),
                "{e}"
            );
        }
    }
}
