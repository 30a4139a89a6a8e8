//! Weka's ARFF format in and out (`.arff`, and gzip-compressed `.arff.gz`): nominal and numeric
//! attributes, `?` for missing, quoted names and values, `%` comments, optional `{w}` row
//! weights. The class is the last attribute and must be nominal. Errors name the file and line.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::read::MultiGzDecoder;
use flate2::write::GzEncoder;

use super::dataset::{Attribute, AttributeKind, Dataset, MISSING_CLASS, Value};

/// An ARFF read or write failure, naming the file and (when known) the 1-based line.
#[derive(Debug, thiserror::Error)]
pub enum ArffError {
    #[error("{}:{line}: {message}", path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Header { path: PathBuf, message: String },
}

/// Reads an ARFF file (gzip when the name ends in `.gz`); the last attribute is the class.
pub fn read_arff(path: impl AsRef<Path>) -> Result<Dataset, ArffError> {
    let path = path.as_ref();
    let file = File::open(path).map_err(|source| ArffError::Io {
        path: path.into(),
        source,
    })?;
    let reader: Box<dyn Read> = if is_gz(path) {
        Box::new(MultiGzDecoder::new(file))
    } else {
        Box::new(file)
    };
    parse_arff(BufReader::new(reader), path)
}

/// Writes `data` as ARFF (gzip when the name ends in `.gz`), the class last.
pub fn write_arff(data: &Dataset, path: impl AsRef<Path>) -> Result<(), ArffError> {
    let path = path.as_ref();
    let io = |source| ArffError::Io {
        path: path.into(),
        source,
    };
    let file = File::create(path).map_err(io)?;
    if is_gz(path) {
        let mut w = GzEncoder::new(BufWriter::new(file), Compression::default());
        write_arff_to(data, &mut w).map_err(io)?;
        w.finish().map_err(io)?.flush().map_err(io)
    } else {
        let mut w = BufWriter::new(file);
        write_arff_to(data, &mut w).map_err(io)?;
        w.flush().map_err(io)
    }
}

fn is_gz(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"))
}

/// Writes `data` as ARFF text to any writer.
pub fn write_arff_to(data: &Dataset, w: &mut impl Write) -> std::io::Result<()> {
    writeln!(w, "@relation {}\n", quote(&data.relation))?;
    for a in data.attributes() {
        match &a.kind {
            AttributeKind::Numeric => writeln!(w, "@attribute {} numeric", quote(&a.name))?,
            AttributeKind::Nominal(v) => {
                writeln!(w, "@attribute {} {{{}}}", quote(&a.name), join_quoted(v))?
            }
        }
    }
    writeln!(
        w,
        "@attribute {} {{{}}}\n\n@data",
        quote(data.class_name()),
        join_quoted(data.class_values())
    )?;
    let mut line = String::new();
    for row in 0..data.num_rows() {
        line.clear();
        for a in 0..data.num_attributes() {
            match (data.value(a, row), &data.attribute(a).kind) {
                (Value::Missing, _) => line.push('?'),
                (Value::Numeric(x), _) => line.push_str(&format!("{x}")),
                (Value::Nominal(c), AttributeKind::Nominal(v)) => {
                    line.push_str(&quote(&v[c as usize]))
                }
                (Value::Nominal(c), AttributeKind::Numeric) => line.push_str(&c.to_string()),
            }
            line.push(',');
        }
        match data.labels()[row] {
            MISSING_CLASS => line.push('?'),
            l => line.push_str(&quote(&data.class_values()[l as usize])),
        }
        let wt = data.weights()[row];
        if wt != 1.0 {
            line.push_str(&format!(",{{{wt}}}"));
        }
        writeln!(w, "{line}")?;
    }
    Ok(())
}

fn join_quoted(v: &[String]) -> String {
    v.iter().map(|s| quote(s)).collect::<Vec<_>>().join(",")
}

/// Quotes a name or value the way Weka does when it holds characters special to ARFF.
fn quote(s: &str) -> String {
    let special = s.is_empty()
        || s == "?"
        || s.chars()
            .any(|c| c.is_whitespace() || ",'\"{}%\\".contains(c));
    if !special {
        return s.to_string();
    }
    let mut out = String::with_capacity(s.len() + 2);
    out.push('\'');
    for c in s.chars() {
        match c {
            '\'' => out.push_str("\\'"),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\t' => out.push_str("\\t"),
            '\r' => out.push_str("\\r"),
            c => out.push(c),
        }
    }
    out.push('\'');
    out
}

/// One token of a header or data line.
#[derive(Debug, PartialEq)]
struct Token {
    text: String,
    quoted: bool,
}

/// Splits `s` into tokens: separated by commas (data lines) or by whitespace and commas
/// (header lines), honouring single and double quotes with backslash escapes. `{` and `}`
/// come out as tokens of their own.
fn tokenize(s: &str, header: bool) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = s.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    let is_sep = |c: char| c == ',' || c == '{' || c == '}' || (header && c.is_whitespace());
    // In data lines a comma must follow a value: `expect_value` is set after a comma.
    let mut expect_value = false;
    loop {
        while i < chars.len() && (chars[i].is_whitespace() || (header && chars[i] == ',')) {
            i += 1;
        }
        if i == chars.len() {
            if expect_value {
                return Err("missing value after the last comma".into());
            }
            break;
        }
        let c = chars[i];
        if c == '{' || c == '}' {
            out.push(Token {
                text: c.to_string(),
                quoted: false,
            });
            i += 1;
        } else if c == ',' {
            return Err("empty value between commas".into());
        } else if c == '\'' || c == '"' {
            let mut text = String::new();
            i += 1;
            loop {
                match chars.get(i) {
                    None => return Err(format!("unterminated quote {c}")),
                    Some('\\') => {
                        text.push(match chars.get(i + 1) {
                            Some('n') => '\n',
                            Some('t') => '\t',
                            Some('r') => '\r',
                            Some(&e) => e,
                            None => return Err("dangling backslash".into()),
                        });
                        i += 2;
                    }
                    Some(&x) if x == c => {
                        i += 1;
                        break;
                    }
                    Some(&x) => {
                        text.push(x);
                        i += 1;
                    }
                }
            }
            out.push(Token { text, quoted: true });
        } else {
            let start = i;
            while i < chars.len() && !is_sep(chars[i]) {
                i += 1;
            }
            let text: String = chars[start..i]
                .iter()
                .collect::<String>()
                .trim()
                .to_string();
            out.push(Token {
                text,
                quoted: false,
            });
        }
        expect_value = false;
        if !header && c != '{' && c != '}' {
            while i < chars.len() && chars[i].is_whitespace() {
                i += 1;
            }
            match chars.get(i) {
                None => {}
                Some(',') => {
                    i += 1;
                    expect_value = true;
                }
                Some('{') | Some('}') => {}
                Some(&x) => return Err(format!("unexpected `{x}` after a value")),
            }
        }
    }
    Ok(out)
}

fn parse_arff(reader: impl BufRead, path: &Path) -> Result<Dataset, ArffError> {
    let err = |line: usize, message: String| ArffError::Parse {
        path: path.into(),
        line,
        message,
    };
    let mut relation = String::new();
    let mut attrs: Vec<Attribute> = Vec::new();
    let mut data: Option<Dataset> = None;
    let mut row = Vec::new();
    let mut class_line = 0;
    for (i, line) in reader.lines().enumerate() {
        let lineno = i + 1;
        let line = line.map_err(|e| err(lineno, format!("cannot read: {e}")))?;
        let t = line.trim();
        if t.is_empty() || t.starts_with('%') {
            continue;
        }
        if let Some(ds) = &mut data {
            parse_data_line(t, ds, &mut row).map_err(|m| err(lineno, m))?;
            continue;
        }
        let lower = t.to_ascii_lowercase();
        if lower.starts_with("@relation") {
            let toks = tokenize(&t["@relation".len()..], true).map_err(|m| err(lineno, m))?;
            relation = toks.into_iter().next().map(|t| t.text).unwrap_or_default();
        } else if lower.starts_with("@attribute") {
            let toks = tokenize(&t["@attribute".len()..], true).map_err(|m| err(lineno, m))?;
            let mut it = toks.into_iter();
            let name = it
                .next()
                .ok_or_else(|| err(lineno, "@attribute without a name".into()))?
                .text;
            if attrs.iter().any(|a| a.name == name) {
                return Err(err(lineno, format!("attribute `{name}` declared twice")));
            }
            let ty = it
                .next()
                .ok_or_else(|| err(lineno, format!("attribute `{name}` has no type")))?;
            let kind = if ty.text == "{" && !ty.quoted {
                let mut values = Vec::new();
                let mut closed = false;
                for tok in it.by_ref() {
                    if tok.text == "}" && !tok.quoted {
                        closed = true;
                        break;
                    }
                    if values.contains(&tok.text) {
                        return Err(err(
                            lineno,
                            format!("attribute `{name}` declares value `{}` twice", tok.text),
                        ));
                    }
                    values.push(tok.text);
                }
                if !closed {
                    return Err(err(lineno, format!("attribute `{name}`: missing `}}`")));
                }
                AttributeKind::Nominal(values)
            } else {
                match ty.text.to_ascii_lowercase().as_str() {
                    "numeric" | "real" | "integer" => AttributeKind::Numeric,
                    other => {
                        return Err(err(
                            lineno,
                            format!(
                                "attribute `{name}`: unsupported type `{other}` (only nominal and numeric)"
                            ),
                        ));
                    }
                }
            };
            if let Some(extra) = it.next() {
                return Err(err(
                    lineno,
                    format!(
                        "attribute `{name}`: unexpected `{}` after the type",
                        extra.text
                    ),
                ));
            }
            attrs.push(Attribute { name, kind });
            class_line = lineno;
        } else if lower.starts_with("@data") {
            let class = attrs
                .pop()
                .ok_or_else(|| err(lineno, "@data before any @attribute".into()))?;
            let AttributeKind::Nominal(class_values) = class.kind else {
                return Err(err(
                    class_line,
                    format!(
                        "the class (last attribute) `{}` must be nominal",
                        class.name
                    ),
                ));
            };
            let ds = Dataset::new(
                relation.clone(),
                std::mem::take(&mut attrs),
                class.name,
                class_values,
            )
            .map_err(|e| err(class_line, e.to_string()))?;
            data = Some(ds);
        } else {
            return Err(err(
                lineno,
                format!(
                    "expected @relation, @attribute or @data, found `{}`",
                    truncate(t)
                ),
            ));
        }
    }
    data.ok_or_else(|| ArffError::Header {
        path: path.into(),
        message: "no @data section".into(),
    })
}

fn truncate(s: &str) -> String {
    s.chars().take(40).collect()
}

fn parse_data_line(t: &str, ds: &mut Dataset, row: &mut Vec<Value>) -> Result<(), String> {
    if t.starts_with('{') {
        return Err("sparse ARFF rows are not supported".into());
    }
    let toks = tokenize(t, false)?;
    let n = ds.num_attributes();
    // Optional trailing weight `{w}`.
    let (vals, weight) = match toks.as_slice() {
        [rest @ .., o, w, c] if o.text == "{" && c.text == "}" && !o.quoted && !c.quoted => {
            let w: f64 = w
                .text
                .parse()
                .map_err(|_| format!("bad row weight `{}`", w.text))?;
            (rest, w)
        }
        all => (all, 1.0),
    };
    if vals.len() != n + 1 {
        return Err(format!("expected {} values, found {}", n + 1, vals.len()));
    }
    row.clear();
    for (a, tok) in ds.attributes().iter().zip(vals) {
        if tok.text == "?" && !tok.quoted {
            row.push(Value::Missing);
            continue;
        }
        row.push(match &a.kind {
            AttributeKind::Numeric => {
                let x: f64 = tok.text.parse().map_err(|_| {
                    format!("attribute `{}`: `{}` is not a number", a.name, tok.text)
                })?;
                if !x.is_finite() {
                    return Err(format!(
                        "attribute `{}`: `{}` is not a finite number",
                        a.name, tok.text
                    ));
                }
                Value::Numeric(x)
            }
            AttributeKind::Nominal(v) => {
                let c = v.iter().position(|s| *s == tok.text).ok_or_else(|| {
                    format!(
                        "attribute `{}`: value `{}` is not declared",
                        a.name, tok.text
                    )
                })?;
                Value::Nominal(c as u16)
            }
        });
    }
    let ctok = &vals[n];
    let label = if ctok.text == "?" && !ctok.quoted {
        MISSING_CLASS
    } else {
        ds.class_index(&ctok.text).ok_or_else(|| {
            format!(
                "class `{}`: value `{}` is not declared",
                ds.class_name(),
                ctok.text
            )
        })? as u16
    };
    ds.push_row(row, label, weight).map_err(|e| e.to_string())
}

/// Parses ARFF text held in memory; `name` is used in error messages.
pub fn parse_arff_str(text: &str, name: &str) -> Result<Dataset, ArffError> {
    parse_arff(text.as_bytes(), Path::new(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokenizer_handles_quotes_and_braces() {
        let t = tokenize(" 'my name' {a, 'b c',d}", true).unwrap();
        let texts: Vec<_> = t.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts, ["my name", "{", "a", "b c", "d", "}"]);
        let t = tokenize("1, 'x,y' ,?,2.5", false).unwrap();
        let texts: Vec<_> = t.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(texts, ["1", "x,y", "?", "2.5"]);
        assert!(tokenize("1,,2", false).is_err());
    }

    #[test]
    fn quote_only_when_needed() {
        assert_eq!(quote("c0"), "c0");
        assert_eq!(quote("a b"), "'a b'");
        assert_eq!(quote("it's"), "'it\\'s'");
        assert_eq!(quote("?"), "'?'");
    }
}
