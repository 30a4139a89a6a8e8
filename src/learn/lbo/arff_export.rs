//! Exporting a data set from traces to Weka's ARFF (`.arff`, or `.arff.gz` gzip), for
//! people who want to try Weka or sklearn on our data.

use super::features::StateSpec;
use super::observed::{Observed, Vocab};
use flate2::Compression;
use flate2::write::GzEncoder;
use std::io::Write;
use std::path::Path;

/// ARFF-quotes a name when it needs it.
fn quote(s: &str) -> String {
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
        && !s.is_empty()
    {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\\', "\\\\").replace('\'', "\\'"))
    }
}

/// Writes rows `rows` of `data`, encoded with `state` and labelled with `vocab`, as ARFF;
/// the episode is the first attribute (`episode`, numeric) so folds by episode can be made
/// outside qsrmicro too. Returns the number of rows written.
pub fn write_arff(
    data: &Observed,
    state: &StateSpec,
    vocab: &Vocab,
    rows: &[u32],
    relation: &str,
    path: &Path,
) -> std::io::Result<usize> {
    let file = std::fs::File::create(path)?;
    let mut w: Box<dyn Write> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(std::io::BufWriter::new(GzEncoder::new(
            file,
            Compression::default(),
        )))
    } else {
        Box::new(std::io::BufWriter::new(file))
    };
    let t = data.table(state, vocab, rows);
    writeln!(
        w,
        "% qsrmicro {} export: one row per own unit per frame",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        w,
        "% representation: {}",
        serde_json::to_string(state).unwrap_or_default()
    )?;
    writeln!(
        w,
        "% actions: {}",
        serde_json::to_string(&vocab.spec).unwrap_or_default()
    )?;
    writeln!(w, "@relation {}", quote(relation))?;
    writeln!(w, "@attribute episode numeric")?;
    for f in &t.features {
        if f.card == 0 {
            writeln!(w, "@attribute {} numeric", quote(&f.name))?;
        } else {
            let vals: Vec<String> = (0..f.card).map(|v| v.to_string()).collect();
            writeln!(w, "@attribute {} {{{}}}", quote(&f.name), vals.join(","))?;
        }
    }
    let names: Vec<String> = vocab.names().iter().map(|n| quote(n)).collect();
    writeln!(w, "@attribute action {{{}}}", names.join(","))?;
    writeln!(w, "@data")?;
    let mut line = String::new();
    for r in 0..t.len() {
        line.clear();
        line.push_str(&t.groups[r].to_string());
        for (f, &v) in t.features.iter().zip(t.row(r)) {
            line.push(',');
            if f.card == 0 {
                line.push_str(&v.to_string());
            } else {
                line.push_str(&(v as u32).to_string());
            }
        }
        line.push(',');
        match names.get(t.y[r] as usize) {
            Some(n) => line.push_str(n),
            None => line.push('?'),
        }
        writeln!(w, "{line}")?;
    }
    w.flush()?;
    Ok(t.len())
}
