//! Reference trajectories r_d(t) (Assumption 2): analytic position and its first three
//! derivatives, the flat-output pose (ψ_r, v_r, ω_r and their rates), and the task schedule
//! with C² blends at every switch, scheduled or live (METHOD.md 1.2). The two-link arm's
//! kinematics and the joint references of its tip's path: [`ArmKinematics`], [`check_reach`].

use crate::config::{ReferenceSpec, Scenario, Schedule};
use crate::math::portable;
use nalgebra::Vector2;

mod arm;
pub use arm::{ArmKinematics, MIN_REACH_MARGIN, check_reach};

/// Position and its first three time derivatives.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Jet {
    pub p: Vector2<f64>,
    pub dp: Vector2<f64>,
    pub ddp: Vector2<f64>,
    pub dddp: Vector2<f64>,
}

impl Jet {
    fn scale(&self, s: f64) -> Jet {
        Jet {
            p: self.p * s,
            dp: self.dp * s,
            ddp: self.ddp * s,
            dddp: self.dddp * s,
        }
    }
    fn add(&self, o: &Jet) -> Jet {
        Jet {
            p: self.p + o.p,
            dp: self.dp + o.dp,
            ddp: self.ddp + o.ddp,
            dddp: self.dddp + o.dddp,
        }
    }
    fn sub(&self, o: &Jet) -> Jet {
        self.add(&o.scale(-1.0))
    }
}

/// The reference pose of a nonholonomic robot that follows the path exactly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RefPose {
    pub jet: Jet,
    /// ψ_r = atan2(ẏ, ẋ), in (−π, π].
    pub psi: f64,
    /// v_r = ‖ṗ‖.
    pub v: f64,
    /// ω_r = (ẋÿ − ẏẍ)/v_r².
    pub omega: f64,
    /// v̇_r.
    pub dv: f64,
    /// ω̇_r.
    pub domega: f64,
}

impl RefPose {
    pub fn from_jet(jet: Jet) -> RefPose {
        let (dx, dy) = (jet.dp.x, jet.dp.y);
        let (ddx, ddy) = (jet.ddp.x, jet.ddp.y);
        let (dddx, dddy) = (jet.dddp.x, jet.dddp.y);
        let v2 = dx * dx + dy * dy;
        let v = v2.sqrt();
        if v < 1e-9 {
            // At rest the heading is that of the acceleration; no turning rate.
            return RefPose {
                jet,
                psi: libm::atan2(ddy, ddx),
                v,
                omega: 0.0,
                dv: (ddx * ddx + ddy * ddy).sqrt(),
                domega: 0.0,
            };
        }
        let omega = (dx * ddy - dy * ddx) / v2;
        let dv = (dx * ddx + dy * ddy) / v;
        let domega = (dx * dddy - dy * dddx) / v2 - 2.0 * omega * dv / v;
        RefPose {
            jet,
            psi: libm::atan2(dy, dx),
            v,
            omega,
            dv,
            domega,
        }
    }
}

/// r_d(t) of one task.
pub fn eval(spec: &ReferenceSpec, t: f64) -> Jet {
    match spec {
        ReferenceSpec::Circle {
            center,
            radius,
            angular_rate,
            phase,
            weave,
        } => {
            let w = *angular_rate;
            let th = w * t + phase;
            // ρ(t) and its derivatives.
            let (mut r0, mut r1, mut r2, mut r3) = (*radius, 0.0, 0.0, 0.0);
            if let Some(wv) = weave {
                let u = (t - wv.start) / wv.period;
                if (0.0..=1.0).contains(&u) {
                    let k = 2.0 * std::f64::consts::PI / wv.period;
                    let (s, c) = portable::sin_cos(k * (t - wv.start));
                    r0 += wv.amplitude * s * s * s;
                    r1 = wv.amplitude * 3.0 * s * s * c * k;
                    r2 = wv.amplitude * (6.0 * s * c * c - 3.0 * s * s * s) * k * k;
                    r3 = wv.amplitude * (6.0 * c * c * c - 21.0 * s * s * c) * k * k * k;
                }
            }
            // p = c + ρ e(θ), e = [cos θ, sin θ], e' = w n, n = [−sin θ, cos θ], n' = −w e.
            let (s, c) = portable::sin_cos(th);
            let e = Vector2::new(c, s);
            let n = Vector2::new(-s, c);
            let p = Vector2::new(center[0], center[1]) + e * r0;
            let dp = e * r1 + n * (r0 * w);
            let ddp = e * (r2 - r0 * w * w) + n * (2.0 * r1 * w);
            let dddp = e * (r3 - 3.0 * r1 * w * w) + n * (3.0 * r2 * w - r0 * w * w * w);
            Jet { p, dp, ddp, dddp }
        }
        ReferenceSpec::Lemniscate {
            center,
            amplitude,
            angular_rate,
            phase,
        } => {
            let (a, w) = (*amplitude, *angular_rate);
            let th = w * t + phase;
            let (s1, c1) = portable::sin_cos(th);
            let (s2, c2) = portable::sin_cos(2.0 * th);
            let h = a / 2.0;
            Jet {
                p: Vector2::new(center[0] + a * s1, center[1] + h * s2),
                dp: Vector2::new(a * w * c1, h * 2.0 * w * c2),
                ddp: Vector2::new(-a * w * w * s1, -h * 4.0 * w * w * s2),
                dddp: Vector2::new(-a * w * w * w * c1, -h * 8.0 * w * w * w * c2),
            }
        }
        ReferenceSpec::Sinusoid {
            start,
            heading,
            speed,
            amplitude,
            wavelength,
        } => {
            let k = 2.0 * std::f64::consts::PI / wavelength;
            let along = speed * t;
            let (s, c) = portable::sin_cos(k * along);
            let kv = k * speed;
            // Local frame: along-track u = [cos h, sin h], lateral l = [−sin h, cos h].
            let (sh, ch) = portable::sin_cos(*heading);
            let u = Vector2::new(ch, sh);
            let l = Vector2::new(-sh, ch);
            Jet {
                p: Vector2::new(start[0], start[1]) + u * along + l * (amplitude * s),
                dp: u * *speed + l * (amplitude * kv * c),
                ddp: l * (-amplitude * kv * kv * s),
                dddp: l * (-amplitude * kv * kv * kv * c),
            }
        }
        ReferenceSpec::Line {
            start,
            heading,
            speed,
        } => {
            let (sh, ch) = portable::sin_cos(*heading);
            let u = Vector2::new(ch, sh);
            Jet {
                p: Vector2::new(start[0], start[1]) + u * (speed * t),
                dp: u * *speed,
                ddp: Vector2::zeros(),
                dddp: Vector2::zeros(),
            }
        }
    }
}

/// Quintic smootherstep s(u) = 6u⁵ − 15u⁴ + 10u³ and its first three derivatives in t.
fn smootherstep(u: f64, tb: f64) -> [f64; 4] {
    let u = u.clamp(0.0, 1.0);
    let u2 = u * u;
    let u3 = u2 * u;
    [
        u3 * (10.0 + u * (-15.0 + 6.0 * u)),
        30.0 * u2 * (1.0 - u) * (1.0 - u) / tb,
        (60.0 * u - 180.0 * u2 + 120.0 * u3) / (tb * tb),
        (60.0 - 360.0 * u + 360.0 * u2) / (tb * tb * tb),
    ]
}

/// What is being followed now: one task, or a blend from an earlier source into a task.
#[derive(Clone, Debug, PartialEq)]
enum Source {
    Task(usize),
    Blend {
        from: Box<Source>,
        to: usize,
        start: f64,
    },
}

/// The task schedule (list of task, start, end) with smooth switches and live switches.
#[derive(Clone, Debug)]
pub struct TaskSchedule {
    references: Vec<ReferenceSpec>,
    /// Remaining planned switches (time, task), in order.
    planned: Vec<(f64, usize)>,
    blend: f64,
    source: Source,
    /// The task now active (the target of any blend in progress).
    current: usize,
    /// The arm's kinematics: the paths are its tip's, followed in joint space (the joint jet
    /// by inverse kinematics); `None`: the robot's, followed as they are.
    kinematics: Option<ArmKinematics>,
}

impl TaskSchedule {
    pub fn new(references: Vec<ReferenceSpec>, schedule: &Schedule) -> TaskSchedule {
        let first = schedule.segments.first().map_or(0, |s| s.task);
        let planned = schedule
            .segments
            .windows(2)
            .filter(|w| w[1].task != w[0].task)
            .map(|w| (w[1].start, w[1].task))
            .collect();
        TaskSchedule {
            references,
            planned,
            blend: schedule.blend,
            source: Source::Task(first),
            current: first,
            kinematics: None,
        }
    }

    /// The schedule of `s`: its tasks' references, its schedule and, for an arm, its kinematics.
    pub fn of(s: &Scenario) -> TaskSchedule {
        let mut schedule = TaskSchedule::new(
            s.tasks.iter().map(|t| t.reference.clone()).collect(),
            &s.schedule,
        );
        schedule.kinematics = ArmKinematics::of_plant(&s.plant);
        schedule
    }

    /// The tip path's jet now (the blended task paths, before any inverse kinematics).
    pub fn path(&self, t: f64) -> Jet {
        self.jet(&self.source, t)
    }

    /// The active task.
    pub fn current_task(&self) -> usize {
        self.current
    }

    /// Number of tasks.
    pub fn task_count(&self) -> usize {
        self.references.len()
    }

    /// The reference specification of task `k`.
    pub fn reference(&self, k: usize) -> &ReferenceSpec {
        &self.references[k]
    }

    /// Advance the schedule to time `t`; returns the new task if a switch happened.
    pub fn advance(&mut self, t: f64) -> Option<usize> {
        let mut switched = None;
        while let Some(&(ts, task)) = self.planned.first() {
            if t + 1e-12 < ts {
                break;
            }
            self.planned.remove(0);
            if task != self.current {
                self.begin_switch(task, ts);
                switched = Some(task);
            }
        }
        // Collapse finished blends so evaluation stays O(1).
        self.source = collapse(
            std::mem::replace(&mut self.source, Source::Task(0)),
            t,
            self.blend,
        );
        switched
    }

    /// Switch to task `k` now (a live switch): the reference blends smoothly into it. The
    /// planned switches after `t` still happen.
    pub fn switch_now(&mut self, k: usize, t: f64) -> bool {
        if k >= self.references.len() || k == self.current {
            return false;
        }
        self.begin_switch(k, t);
        true
    }

    fn begin_switch(&mut self, to: usize, start: f64) {
        let from = std::mem::replace(&mut self.source, Source::Task(to));
        self.source = if self.blend > 0.0 {
            Source::Blend {
                from: Box::new(from),
                to,
                start,
            }
        } else {
            Source::Task(to)
        };
        self.current = to;
    }

    /// The reference pose now: of the path (the robot), or of the joint path that puts the
    /// arm's tip on it.
    pub fn pose(&self, t: f64) -> RefPose {
        let jet = self.jet(&self.source, t);
        match &self.kinematics {
            None => RefPose::from_jet(jet),
            Some(k) => RefPose::from_jet(k.joint_jet(&jet)),
        }
    }

    /// Task `k`'s reference pose at `t` alone (no schedule, no blend): of its path (the
    /// robot), or of the joint path that puts the arm's tip on it.
    pub fn task_pose(&self, k: usize, t: f64) -> RefPose {
        let jet = eval(&self.references[k], t);
        match &self.kinematics {
            None => RefPose::from_jet(jet),
            Some(kin) => RefPose::from_jet(kin.joint_jet(&jet)),
        }
    }

    fn jet(&self, source: &Source, t: f64) -> Jet {
        match source {
            Source::Task(k) => eval(&self.references[*k], t),
            Source::Blend { from, to, start } => {
                let a = self.jet(from, t);
                let b = eval(&self.references[*to], t);
                let [s, s1, s2, s3] = smootherstep((t - start) / self.blend, self.blend);
                // Leibniz: (a + s (b − a))^(n).
                let d = b.sub(&a);
                Jet {
                    p: a.p + d.p * s,
                    dp: a.dp + d.dp * s + d.p * s1,
                    ddp: a.ddp + d.ddp * s + d.dp * (2.0 * s1) + d.p * s2,
                    dddp: a.dddp + d.dddp * s + d.ddp * (3.0 * s1) + d.dp * (3.0 * s2) + d.p * s3,
                }
            }
        }
    }
}

fn collapse(source: Source, t: f64, blend: f64) -> Source {
    match source {
        Source::Blend { to, start, .. } if t >= start + blend => Source::Task(to),
        Source::Blend { from, to, start } => Source::Blend {
            from: Box::new(collapse(*from, t, blend)),
            to,
            start,
        },
        s => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ScheduleSegment, Weave};

    fn specs() -> Vec<ReferenceSpec> {
        vec![
            ReferenceSpec::Circle {
                center: [0.3, -0.2],
                radius: 2.5,
                angular_rate: 0.2,
                phase: 0.4,
                weave: Some(Weave {
                    amplitude: 0.6,
                    start: 1.0,
                    period: 10.0,
                }),
            },
            ReferenceSpec::Lemniscate {
                center: [1.0, 2.0],
                amplitude: 3.0,
                angular_rate: 0.15,
                phase: 0.1,
            },
            ReferenceSpec::Sinusoid {
                start: [0.0, 1.0],
                heading: 0.3,
                speed: 0.5,
                amplitude: 0.4,
                wavelength: 4.0,
            },
            ReferenceSpec::Line {
                start: [1.0, 1.0],
                heading: -0.7,
                speed: 0.4,
            },
        ]
    }

    /// Each analytic derivative matches a central difference of the one below.
    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-5;
        for spec in specs() {
            for &t in &[0.3, 2.7, 6.1, 9.9] {
                let j = eval(&spec, t);
                let (a, b) = (eval(&spec, t + h), eval(&spec, t - h));
                let fd1 = (a.p - b.p) / (2.0 * h);
                let fd2 = (a.dp - b.dp) / (2.0 * h);
                let fd3 = (a.ddp - b.ddp) / (2.0 * h);
                assert!((fd1 - j.dp).norm() < 1e-6, "{spec:?} dp at {t}");
                assert!((fd2 - j.ddp).norm() < 1e-6, "{spec:?} ddp at {t}");
                assert!((fd3 - j.dddp).norm() < 1e-5, "{spec:?} dddp at {t}");
                let (pa, pb, p) = (
                    RefPose::from_jet(a),
                    RefPose::from_jet(b),
                    RefPose::from_jet(j),
                );
                assert!(((pa.v - pb.v) / (2.0 * h) - p.dv).abs() < 1e-5);
                assert!(((pa.omega - pb.omega) / (2.0 * h) - p.domega).abs() < 1e-5);
            }
        }
    }

    /// A switch never makes the reference jump: position, velocity and acceleration are
    /// continuous across the blend start and end.
    #[test]
    fn switches_are_c2_continuous() {
        let schedule = Schedule {
            blend: 1.0,
            segments: vec![
                ScheduleSegment {
                    task: 0,
                    start: 0.0,
                    end: 5.0,
                },
                ScheduleSegment {
                    task: 1,
                    start: 5.0,
                    end: 10.0,
                },
            ],
        };
        let mut s = TaskSchedule::new(specs(), &schedule);
        let dt = 1e-4;
        let mut prev: Option<Jet> = None;
        let mut t = 4.0;
        while t < 7.0 {
            s.advance(t);
            let j = s.pose(t).jet;
            if let Some(p) = prev {
                assert!((j.p - p.p).norm() < 1e-3, "position jump at {t}");
                assert!((j.dp - p.dp).norm() < 1e-2, "velocity jump at {t}");
                assert!((j.ddp - p.ddp).norm() < 5e-2, "acceleration jump at {t}");
            }
            prev = Some(j);
            t += dt;
        }
        assert_eq!(s.current_task(), 1);
        // A live switch mid-way stays continuous too.
        let before = s.pose(7.0).jet;
        assert!(s.switch_now(2, 7.0));
        let after = s.pose(7.0).jet;
        assert!((before.p - after.p).norm() < 1e-12);
        assert!((before.dp - after.dp).norm() < 1e-12);
    }
}
