//! Players. Every player — the built-in behaviour, the scripted expert, a random floor,
//! a learned model, a human — implements [`Agent`]: it gets an [`Observation`] and
//! returns [`Command`]s. It cannot tell the emulator from StarCraft.

pub mod builtin;
pub mod expert;
pub mod handover;
pub mod human;
pub mod learned;
pub mod oracle;
pub mod random;
pub mod rl;
pub mod shared;
pub mod timed;

pub use crate::game::{Agent, EpisodeInfo};

/// An agent spec that names no known agent.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", match &self.reason {
    Some(r) => format!("agent `{}`: {r}", self.spec),
    None => format!("unknown agent `{}` (known: {})", self.spec, self.known),
})]
pub struct AgentError {
    pub spec: String,
    pub known: String,
    /// Why a known kind of agent could not be made (e.g. a bad `learned:` model file).
    pub reason: Option<String>,
}

/// The agent specs [`by_name`] knows.
pub const KNOWN_AGENTS: &[&str] = &[
    "builtin",
    "expert",
    "random",
    "learned:PATH",
    "oracle",
    "oracle:PATH",
    "handover:PHASE:AGENT",
    "human:PROFILE",
    "rl:PATH",
];

/// The files an agent spec plays from (a `learned:` model, an `rl:` policy, an
/// `oracle:` model; a handover's agents' too), so that a job's configuration can say
/// which bytes it played, not only which paths.
pub fn spec_files(spec: &str) -> Vec<std::path::PathBuf> {
    let spec = spec.trim();
    if let Some(rest) = spec.strip_prefix("handover:") {
        return rest
            .split_once(':')
            .map_or_else(Vec::new, |(_, agent)| spec_files(agent));
    }
    ["learned:", "rl:", "oracle:"]
        .iter()
        .find_map(|p| spec.strip_prefix(p))
        .map(|rest| rest.split_once('?').map_or(rest, |(path, _)| path))
        .filter(|path| !path.is_empty())
        .map(|path| vec![std::path::PathBuf::from(path)])
        .unwrap_or_default()
}

/// Makes a fresh agent from its spec (`"builtin"`, `"expert"`, `"random"`, …).
pub fn by_name(spec: &str) -> Result<Box<dyn Agent>, AgentError> {
    match spec.trim() {
        "builtin" => Ok(Box::new(builtin::Builtin::new())),
        "expert" => Ok(Box::new(expert::Expert::new())),
        "random" => Ok(Box::new(random::RandomAgent::new())),
        other => match other
            .strip_prefix("learned:")
            .map(|rest| learned::from_spec(other, rest).map(|a| Box::new(a) as Box<dyn Agent>))
            .or_else(|| {
                other
                    .strip_prefix("rl:")
                    .map(|rest| rl::from_spec(other, rest).map(|a| Box::new(a) as Box<dyn Agent>))
            })
            .or_else(|| {
                other
                    .strip_prefix("human:")
                    .map(|rest| human::from_spec(rest).map(|a| Box::new(a) as Box<dyn Agent>))
            })
            .or_else(|| {
                other.strip_prefix("handover:").map(|rest| {
                    handover::from_spec(other, rest).map(|a| Box::new(a) as Box<dyn Agent>)
                })
            })
            .or_else(|| {
                oracle::spec_rest(other).map(|rest| {
                    oracle::from_spec(other, rest).map(|a| Box::new(a) as Box<dyn Agent>)
                })
            }) {
            Some(made) => match made {
                Ok(a) => Ok(a),
                Err(reason) => Err(AgentError {
                    spec: other.to_string(),
                    known: KNOWN_AGENTS.join(", "),
                    reason: Some(reason),
                }),
            },
            None => Err(AgentError {
                spec: other.to_string(),
                known: KNOWN_AGENTS.join(", "),
                reason: None,
            }),
        },
    }
}
