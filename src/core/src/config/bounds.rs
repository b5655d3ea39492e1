//! Resource bounds: what a run will need (steps, IRL window samples, trace rows, network
//! parameters, RBF count), computed with checked arithmetic from a field-valid scenario before
//! anything is allocated, and refused in one line when it passes a documented limit (README
//! "Limits"). The limits are generous for real use: the built-in scenarios need a few
//! thousandths of each.

use super::validate::{ScenarioError, count, whole_steps};
use super::{InputMap, NetSpec, RbfGrid, Scenario, SvdPath};

/// At most this many integration steps in a run (`duration / dt`): about an hour of wall time.
pub const MAX_STEPS: u64 = 1_000_000_000;
/// At most this many steps in the IRL window (`method.window / dt`): each critic keeps one
/// input vector per step of the window.
pub const MAX_WINDOW_STEPS: u64 = 100_000;
/// At most this many trace rows (`duration / (dt · record_every)`): `trace.csv` is about
/// 1 KB a row.
pub const MAX_TRACE_ROWS: u64 = 10_000_000;
/// At most this many weights in one network (inputs × neurons + neurons × outputs; the
/// identifier: 3 × 2 × neurons).
pub const MAX_NET_PARAMS: u64 = 1_000_000;
/// At most this many hidden neurons with `svd.path = "general"` (a dense N × N Jacobian and
/// its SVD every step).
pub const MAX_GENERAL_SVD_NEURONS: u64 = 2_000;
/// At most this many Gaussians in one `lit` RBF grid (`points_per_axis` to the power of the
/// error dimension).
pub const MAX_RBF: u64 = 100_000;
/// At most this many training steps in all (`episodes · (episode_length + starts ·
/// eval_length) / dt`).
pub const MAX_TRAINING_STEPS: u64 = MAX_STEPS;

/// What a field-valid scenario will need, each count computed with checked arithmetic
/// (`None`: beyond `u64`).
#[derive(Clone, Debug, PartialEq)]
pub struct Needs {
    pub steps: Option<u64>,
    pub window_steps: Option<u64>,
    pub trace_rows: Option<u64>,
    /// Weights of the critic and actor of step 1 and of step 2, and of the identifier.
    pub net_params: [Option<u64>; 5],
    /// Gaussians of `lit`'s step-1 and step-2 grids.
    pub rbf: [Option<u64>; 2],
    pub training_steps: Option<u64>,
}

/// Input length of step 1's and step 2's networks (METHOD.md 1.4: errors, context, κ).
fn net_inputs(s: &Scenario) -> (u64, u64) {
    let n1 = s.method.error_model.dim() as u64;
    let (c1, c2) = s.method.critic_inputs.context_len();
    let len = |n_z: u64, ctx: usize| match s.method.input_map {
        InputMap::Quadratic => 2 * n_z + ctx as u64 + 1,
        _ => n_z + ctx as u64 + 1,
    };
    (len(n1, c1), len(2, c2))
}

fn params(inputs: u64, net: &NetSpec, outputs: u64) -> Option<u64> {
    let n = net.neurons as u64;
    inputs.checked_mul(n)?.checked_add(n.checked_mul(outputs)?)
}

fn rbf_count(grid: &RbfGrid, dims: u32) -> Option<u64> {
    (grid.points_per_axis as u64).checked_pow(dims)
}

impl Needs {
    /// The needs of `s` (its fields already valid: `dt`, `duration` positive and finite).
    pub fn of(s: &Scenario) -> Needs {
        let steps = count(s.duration / s.dt);
        let (in1, in2) = net_inputs(s);
        let dims1 = s.method.error_model.dim() as u32;
        let t = &s.training;
        let per_episode = count(t.episode_length / s.dt).and_then(|e| {
            let eval = count(t.eval_length / s.dt)?.checked_mul(t.eval_starts.len() as u64)?;
            e.checked_add(eval)
        });
        Needs {
            steps,
            window_steps: count(s.method.window / s.dt),
            trace_rows: steps.map(|n| n.div_ceil(s.record_every as u64)),
            net_params: [
                params(in1, &s.critic, 1),
                params(in1, &s.actor, 2),
                params(in2, &s.critic, 1),
                params(in2, &s.actor, 2),
                (s.identifier.neurons as u64).checked_mul(6),
            ],
            rbf: [rbf_count(&s.lit.step1, dims1), rbf_count(&s.lit.step2, 2)],
            training_steps: per_episode.and_then(|p| p.checked_mul(t.episodes as u64)),
        }
    }
}

/// `field `NAME` = VALUE: NEED; at most LIMIT — HINT`.
fn over(
    field: &str,
    value: impl std::fmt::Display,
    need: &str,
    limit: u64,
    hint: &str,
) -> ScenarioError {
    ScenarioError(format!(
        "field `{field}` = {value}: {need}; at most {limit} — {hint}"
    ))
}

/// A number as a person writes it: `1e-12`, not twelve zeros.
fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        x.to_string()
    }
}

fn shown(n: Option<u64>) -> String {
    n.map_or("more than 2^64".to_string(), |n| n.to_string())
}

/// Refuse a scenario whose run passes a limit: the first one, naming the field to change.
pub fn check(s: &Scenario) -> Result<(), ScenarioError> {
    let needs = Needs::of(s);
    let within = |n: Option<u64>, limit: u64| n.is_some_and(|n| n <= limit);
    if !within(needs.steps, MAX_STEPS) {
        return Err(over(
            "dt",
            num(s.dt),
            &format!("{} steps in duration = {}", shown(needs.steps), s.duration),
            MAX_STEPS,
            "raise dt or shorten duration",
        ));
    }
    if let Err(n) = whole_steps(s.duration, s.dt) {
        return Err(ScenarioError(format!(
            "field `duration` = {}: must be a whole number of steps of dt = {} (it is {n} steps)",
            s.duration, s.dt
        )));
    }
    if needs.steps == Some(0) {
        return Err(ScenarioError(format!(
            "field `duration` = {}: must be at least one step of dt = {}",
            s.duration, s.dt
        )));
    }
    if !within(needs.window_steps, MAX_WINDOW_STEPS) {
        return Err(over(
            "method.window",
            num(s.method.window),
            &format!("{} steps of dt = {}", shown(needs.window_steps), s.dt),
            MAX_WINDOW_STEPS,
            "shorten the window or raise dt",
        ));
    }
    if !within(needs.trace_rows, MAX_TRACE_ROWS) {
        return Err(over(
            "record_every",
            s.record_every,
            &format!("{} trace rows", shown(needs.trace_rows)),
            MAX_TRACE_ROWS,
            "record less often or shorten duration",
        ));
    }
    let nets = [
        ("critic.neurons", s.critic.neurons),
        ("actor.neurons", s.actor.neurons),
        ("critic.neurons", s.critic.neurons),
        ("actor.neurons", s.actor.neurons),
        ("identifier.neurons", s.identifier.neurons),
    ];
    for ((field, neurons), n) in nets.into_iter().zip(needs.net_params) {
        if !within(n, MAX_NET_PARAMS) {
            return Err(over(
                field,
                neurons,
                &format!("{} weights in one network", shown(n)),
                MAX_NET_PARAMS,
                "use fewer neurons",
            ));
        }
    }
    if s.svd.path == SvdPath::General {
        for (field, neurons) in [
            ("critic.neurons", s.critic.neurons),
            ("actor.neurons", s.actor.neurons),
        ] {
            if neurons as u64 > MAX_GENERAL_SVD_NEURONS {
                return Err(over(
                    field,
                    neurons,
                    "a dense SVD of that size every step (svd.path = \"general\")",
                    MAX_GENERAL_SVD_NEURONS,
                    "use fewer neurons or svd.path = \"diagonal\"",
                ));
            }
        }
    }
    for ((field, grid), n) in [
        ("lit.step1.points_per_axis", &s.lit.step1),
        ("lit.step2.points_per_axis", &s.lit.step2),
    ]
    .into_iter()
    .zip(needs.rbf)
    {
        if !within(n, MAX_RBF) {
            return Err(over(
                field,
                grid.points_per_axis,
                &format!("{} Gaussians", shown(n)),
                MAX_RBF,
                "use fewer points per axis",
            ));
        }
    }
    if !within(needs.training_steps, MAX_TRAINING_STEPS) {
        return Err(over(
            "training.episodes",
            s.training.episodes,
            &format!("{} training steps", shown(needs.training_steps)),
            MAX_TRAINING_STEPS,
            "train fewer or shorter episodes",
        ));
    }
    Ok(())
}
