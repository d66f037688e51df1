//! Scenarios: a timeline of commands (set a discrete state: energise a solenoid, set a brake
//! command, open a vent) and stop conditions (a duration, or a predicate on an output).

use super::library::Origin;
use crate::error::Result;
use crate::units::{parse_for, parse_quantity, Dim};
use crate::yaml::Node;

#[derive(Clone, Debug)]
pub struct Command {
    pub at_s: f64,
    /// `instance.discrete_state`, e.g. `heu.tbc_percent`, `vent.open`.
    pub target: String,
    pub value: f64,
    pub origin: Origin,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Compare {
    Above,
    Below,
}

/// Stop when an output crosses a value: `until: "tank_b.p > 80 psig"`.
#[derive(Clone, Debug)]
pub struct StopCondition {
    pub output: String,
    pub compare: Compare,
    pub value: f64,
    pub origin: Origin,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    pub name: String,
    pub duration_s: f64,
    pub sample_s: f64,
    pub until: Option<StopCondition>,
    pub commands: Vec<Command>,
    pub origin: Option<Origin>,
}

impl Scenario {
    /// A plain run of `duration_s` with no commands.
    pub fn plain(name: &str, duration_s: f64, sample_s: f64) -> Self {
        Scenario { name: name.into(), duration_s, sample_s, until: None, commands: Vec::new(), origin: None }
    }
}

pub fn parse_scenarios(node: &Node) -> Result<Vec<Scenario>> {
    let mut out = Vec::new();
    for (name, s) in node.entries()? {
        s.only_keys(&["doc", "duration", "sample", "until", "events"])?;
        let dn = s.require("duration")?;
        let duration_s = parse_for(&dn.scalar_text()?, Dim::TIME).map_err(|e| dn.error(e))?;
        if !(duration_s > 0.0) {
            return Err(dn.error("duration must be positive"));
        }
        let sample_s = match s.get("sample") {
            Some(n) => parse_for(&n.scalar_text()?, Dim::TIME).map_err(|e| n.error(e))?,
            None => (duration_s / 500.0).min(0.1),
        };
        if !(sample_s > 0.0) {
            return Err(s.require("sample")?.error("sample must be positive"));
        }
        let until = match s.get("until") {
            Some(u) => Some(parse_until(&u)?),
            None => None,
        };
        let mut commands = Vec::new();
        if let Some(ev) = s.get("events") {
            for e in ev.items()? {
                e.only_keys(&["at", "set"])?;
                let at = e.require("at")?;
                let at_s = parse_for(&at.scalar_text()?, Dim::TIME).map_err(|x| at.error(x))?;
                if at_s < 0.0 || at_s > duration_s {
                    return Err(at.error(format!("event time {at_s} s is outside the run [0, {duration_s}] s")));
                }
                for (target, v) in e.require("set")?.entries()? {
                    let value = parse_quantity(&v.scalar_text()?).map_err(|x| v.error(x))?.si;
                    commands.push(Command { at_s, target, value, origin: Origin::of(&v) });
                }
            }
        }
        commands.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
        out.push(Scenario { name, duration_s, sample_s, until, commands, origin: Some(Origin::of(&s)) });
    }
    Ok(out)
}

fn parse_until(u: &Node) -> Result<StopCondition> {
    let text = u.str()?;
    let (op, compare) = if text.contains('>') { ('>', Compare::Above) } else if text.contains('<') { ('<', Compare::Below) } else {
        return Err(u.error(format!("`until` is written `name.output > value`, got `{text}`")));
    };
    let (lhs, rhs) = text.split_once(op).unwrap();
    let rhs = rhs.trim_start_matches('=');
    let value = parse_quantity(rhs).map_err(|e| u.error(e))?.si;
    Ok(StopCondition { output: lhs.trim().to_string(), compare, value, origin: Origin::of(u) })
}
