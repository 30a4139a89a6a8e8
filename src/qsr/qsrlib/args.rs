//! QSRlib's `dynamic_args`: per-QSR parameters and `qsrs_for`, looked up first in the
//! QSR's own namespace (`{"rcc5": {...}}`), then in `for_all_qsrs` (the QSR's namespace
//! wins), as QSRlib does.

use super::{Qsr, QsrlibError};
use serde_json::{Map, Value};

fn bad(field: &str, msg: impl Into<String>) -> QsrlibError {
    QsrlibError::Args {
        field: field.to_string(),
        msg: msg.into(),
    }
}

/// The parsed `dynamic_args` object.
#[derive(Clone, Debug, Default)]
pub struct DynamicArgs {
    root: Map<String, Value>,
}

impl DynamicArgs {
    /// From the JSON text of a `dynamic_args` object.
    pub fn parse(text: &str) -> Result<Self, QsrlibError> {
        let v: Value = serde_json::from_str(text)
            .map_err(|e| bad("dynamic_args", format!("not valid JSON: {e}")))?;
        Self::from_value(v)
    }

    /// From a JSON value, which must be an object whose namespaces are objects.
    pub fn from_value(v: Value) -> Result<Self, QsrlibError> {
        let Value::Object(root) = v else {
            return Err(bad("dynamic_args", "must be a JSON object"));
        };
        for (k, v) in &root {
            if !v.is_object() && !v.is_null() {
                return Err(bad(k, "a namespace must be a JSON object"));
            }
        }
        Ok(DynamicArgs { root })
    }

    fn ns(&self, name: &str) -> Option<&Map<String, Value>> {
        self.root.get(name).and_then(Value::as_object)
    }

    /// A parameter: the QSR's namespace first, then `for_all_qsrs`; with its field path.
    fn lookup(&self, qsr: Qsr, key: &str) -> Option<(String, &Value)> {
        if let Some(v) = self.ns(qsr.name()).and_then(|m| m.get(key)) {
            return Some((format!("{}.{key}", qsr.name()), v));
        }
        self.ns("for_all_qsrs")
            .and_then(|m| m.get(key))
            .map(|v| (format!("for_all_qsrs.{key}"), v))
    }

    /// `quantisation_factor` for rcc5/rcc8/mos (default 0). A number or numeric string.
    pub fn quantisation_factor(&self, qsr: Qsr) -> Result<f64, QsrlibError> {
        match self.lookup(qsr, "quantisation_factor") {
            None => Ok(0.0),
            Some((f, v)) => as_f64(&f, v),
        }
    }

    /// `qsrs_for` if given: lists of object names (pairs for dyadic QSRs) or names.
    pub fn qsrs_for(&self, qsr: Qsr) -> Result<Option<Vec<Vec<String>>>, QsrlibError> {
        let Some((f, v)) = self.lookup(qsr, "qsrs_for") else {
            return Ok(None);
        };
        let Value::Array(items) = v else {
            return Err(bad(&f, "qsrs_for must be a list"));
        };
        let mut out = Vec::with_capacity(items.len());
        for (i, it) in items.iter().enumerate() {
            match it {
                Value::String(s) => out.push(vec![s.clone()]),
                Value::Array(names) => {
                    let mut t = Vec::with_capacity(names.len());
                    for n in names {
                        match n {
                            Value::String(s) => t.push(s.clone()),
                            other => {
                                return Err(bad(
                                    &format!("{f}[{i}]"),
                                    format!("object names must be strings, not {other}"),
                                ));
                            }
                        }
                    }
                    out.push(t);
                }
                other => {
                    return Err(bad(
                        &format!("{f}[{i}]"),
                        format!("elements of qsrs_for must be strings and/or lists, not {other}"),
                    ));
                }
            }
        }
        Ok(Some(out))
    }

    /// argd's `qsr_relations_and_values` (only in the `argd` namespace, required).
    pub fn argd_relations(&self) -> Result<Vec<(String, f64)>, QsrlibError> {
        let f = "argd.qsr_relations_and_values";
        let v = self
            .ns("argd")
            .and_then(|m| m.get("qsr_relations_and_values"))
            .ok_or_else(|| bad(f, "qsr_relations_and_values not set (argd needs it)"))?;
        let Value::Object(m) = v else {
            return Err(bad(f, "must be an object {label: threshold}"));
        };
        m.iter()
            .map(|(k, v)| match v {
                Value::Number(n) => Ok((k.clone(), n.as_f64().unwrap_or(f64::NAN))),
                other => Err(bad(
                    &format!("{f}.{k}"),
                    format!("threshold must be an int or a float, not {other}"),
                )),
            })
            .collect()
    }

    /// QTC parameters: defaults, then `for_all_qsrs`, then `qtcs`, then the variant's
    /// namespace, each overriding the one before; unknown keys are errors.
    pub fn qtc_params(&self, qsr: Qsr) -> Result<QtcParams, QsrlibError> {
        let mut p = QtcParams::default();
        for ns in ["for_all_qsrs", "qtcs", qsr.name()] {
            let Some(m) = self.ns(ns) else { continue };
            for (k, v) in m {
                let f = format!("{ns}.{k}");
                match k.as_str() {
                    "quantisation_factor" => p.quantisation_factor = as_f64(&f, v)?,
                    "distance_threshold" => p.distance_threshold = as_f64(&f, v)?,
                    "validate" => p.validate = as_bool(&f, v)?,
                    "no_collapse" => p.no_collapse = as_bool(&f, v)?,
                    "qsrs_for" => {}
                    // Parameters of other QSRs may sit in for_all_qsrs; QSRlib rejects
                    // them for QTC, and so do we.
                    _ => return Err(bad(&f, format!("{k} is an unknown parameter for QTC"))),
                }
            }
        }
        Ok(p)
    }
}

/// QSRlib's QTC parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QtcParams {
    pub quantisation_factor: f64,
    pub validate: bool,
    pub no_collapse: bool,
    /// For qtcbcs: QTC_C up to this centre distance, QTC_B beyond.
    pub distance_threshold: f64,
}

impl Default for QtcParams {
    fn default() -> Self {
        QtcParams {
            quantisation_factor: 0.0,
            validate: true,
            no_collapse: false,
            distance_threshold: 1.22,
        }
    }
}

fn as_f64(field: &str, v: &Value) -> Result<f64, QsrlibError> {
    let x = match v {
        Value::Number(n) => n.as_f64(),
        Value::String(s) => s.trim().parse().ok(),
        _ => None,
    };
    match x {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(bad(field, format!("must be a number, not {v}"))),
    }
}

fn as_bool(field: &str, v: &Value) -> Result<bool, QsrlibError> {
    v.as_bool()
        .ok_or_else(|| bad(field, format!("must be true or false, not {v}")))
}
