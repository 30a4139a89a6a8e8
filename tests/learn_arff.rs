//! ARFF: round trips through `.arff` and `.arff.gz`, and error messages naming file and line.

use qsrmicro::learn::arff::{parse_arff_str, read_arff, write_arff};
use qsrmicro::learn::dataset::{MISSING_CLASS, Value};

const SAMPLE: &str = "% a comment
@RELATION 'my data'

@attribute 'unit type' {Dragoon, 'Hydra lisk', \"it's\"}
@attribute hp NUMERIC
@attribute ring integer
% another comment
@attribute class {attack,move,idle}

@data
Dragoon, 100, 1, attack
'Hydra lisk',?,2,move
\"it's\", 12.5, ?, ?
?, -3e2, 0, idle, {0.5}
";

#[test]
fn parses_nominal_numeric_missing_quotes_comments_and_weights() {
    let d = parse_arff_str(SAMPLE, "sample.arff").unwrap();
    assert_eq!(d.relation, "my data");
    assert_eq!(d.num_rows(), 4);
    assert_eq!(d.num_attributes(), 3);
    assert_eq!(d.attribute(0).name, "unit type");
    assert_eq!(d.value(0, 1), Value::Nominal(1));
    assert_eq!(d.value(0, 2), Value::Nominal(2));
    assert_eq!(d.value(1, 1), Value::Missing);
    assert_eq!(d.value(1, 3), Value::Numeric(-300.0));
    assert_eq!(d.value(2, 2), Value::Missing);
    assert_eq!(d.labels(), &[0, 1, MISSING_CLASS, 2]);
    assert_eq!(d.weights(), &[1.0, 1.0, 1.0, 0.5]);
}

#[test]
fn round_trips_through_arff_and_gzip() {
    let d = parse_arff_str(SAMPLE, "sample.arff").unwrap();
    let dir = std::env::temp_dir().join(format!("qsrmicro_arff_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["round.arff", "round.arff.gz"] {
        let p = dir.join(name);
        write_arff(&d, &p).unwrap();
        let back = read_arff(&p).unwrap();
        assert_eq!(back, d, "{name}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn err_of(text: &str) -> String {
    parse_arff_str(text, "bad.arff").unwrap_err().to_string()
}

#[test]
fn errors_name_the_file_and_line() {
    let head =
        "@relation r\n@attribute a {x,y}\n@attribute n numeric\n@attribute class {p,q}\n@data\n";
    let e = err_of(&format!("{head}x,1,p\nz,2,q\n"));
    assert!(
        e.starts_with("bad.arff:7:") && e.contains("value `z` is not declared"),
        "{e}"
    );
    let e = err_of(&format!("{head}x,1,p\ny,2\n"));
    assert!(
        e.starts_with("bad.arff:7:") && e.contains("expected 3 values, found 2"),
        "{e}"
    );
    let e = err_of(&format!("{head}x,one,p\n"));
    assert!(
        e.starts_with("bad.arff:6:") && e.contains("`one` is not a number"),
        "{e}"
    );
    let e = err_of(&format!("{head}x,1,r\n"));
    assert!(e.starts_with("bad.arff:6:") && e.contains("class"), "{e}");
    let e = err_of(&format!("{head}'x,1,p\n"));
    assert!(
        e.starts_with("bad.arff:6:") && e.contains("unterminated quote"),
        "{e}"
    );
    let e = err_of(&format!("{head}x,,p\n"));
    assert!(
        e.starts_with("bad.arff:6:") && e.contains("empty value"),
        "{e}"
    );
    let e = err_of("@relation r\n@attribute s string\n");
    assert!(
        e.starts_with("bad.arff:2:") && e.contains("unsupported type"),
        "{e}"
    );
    let e = err_of("@relation r\n@attribute a {x,y}\n@attribute c numeric\n@data\n1,2\n");
    assert!(
        e.starts_with("bad.arff:3:") && e.contains("must be nominal"),
        "{e}"
    );
    let e = err_of("@relation r\n@attribute a {x,y\n");
    assert!(
        e.starts_with("bad.arff:2:") && e.contains("missing `}`"),
        "{e}"
    );
    let e = err_of("@relation r\n@attribute a {x,y}\n");
    assert!(e.contains("bad.arff") && e.contains("no @data"), "{e}");
    let e = err_of("@relation r\nhello\n");
    assert!(e.starts_with("bad.arff:2:"), "{e}");
    let e = err_of(&format!("{head}{{0 x, 1 2, 2 p}}\n"));
    assert!(e.starts_with("bad.arff:6:") && e.contains("sparse"), "{e}");
}

#[test]
fn missing_file_is_an_error_naming_it() {
    let e = read_arff("/nonexistent/dir/x.arff.gz")
        .unwrap_err()
        .to_string();
    assert!(e.contains("/nonexistent/dir/x.arff.gz"), "{e}");
}
