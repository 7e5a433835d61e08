//! The case-file reference (`docs/case-files.md`) against the parser itself.
//!
//! The keys the parser accepts are discovered from the parser's own error messages: a probe key
//! inserted into a table is rejected with the list of the table's fields (`deny_unknown_fields`),
//! an unknown `kind` with the list of variants, an unknown word with the list of words. So a key
//! added to the schema and not to the page, or a key on the page the parser rejects, fails here.

use std::collections::{BTreeMap, BTreeSet};
use toml::{Table, Value};

const PROBE: &str = "__probe";

/// The smallest valid case: every table the parser requires, nothing else.
const BASE: &str = r#"
dimension = 2
[fluid]
density = 1000.0
viscosity = 0.1
[particles]
spacing = 1e-4
shape = { kind = "circle", center = [0.0, 0.0], radius = 1e-3 }
[time]
end = 1e-3
"#;

/// Fields whose value is untagged (a number or a word, a bool or a table): serde's message for
/// them names no field, so the test says here what they hold. `Some(f)` lists the table form's
/// fields through `f`, which parses a table of just that form.
type TableProbe = fn(&str) -> String;

fn untagged() -> BTreeMap<&'static str, Option<TableProbe>> {
    let shifting: TableProbe =
        |text| match toml::from_str::<meniscus::shifting::ShiftingParams>(text) {
            Ok(_) => String::new(),
            Err(e) => e.message().to_string(),
        };
    BTreeMap::from([
        ("numerics.shifting", Some(shifting)),
        ("surface_tension.eta", None),
        ("surface_tension.chi", None),
        ("time.force_interval", None),
    ])
}

fn base() -> Table {
    BASE.parse().unwrap()
}

/// The parser's message for `base` with `value` set at the dotted `path` (tables on the way
/// created as needed; the last of them given `kind` when it is a tagged variant's), or `None`
/// when it parses.
fn message(path: &[String], value: Value, kind: Option<&str>) -> Option<String> {
    let mut root = base();
    let mut t = &mut root;
    for key in &path[..path.len() - 1] {
        t = t
            .entry(key.clone())
            .or_insert_with(|| Value::Table(Table::new()))
            .as_table_mut()
            .unwrap();
    }
    if let Some(k) = kind {
        t.clear();
        t.insert("kind".into(), Value::String(k.into()));
    }
    t.insert(path.last().unwrap().clone(), value);
    meniscus::case::parse(&toml::to_string(&root).unwrap())
        .err()
        .map(|e| e.0)
}

/// The names in backticks after "expected" in a serde message: `a`, `b` or `c`.
fn expected_names(msg: &str) -> Vec<String> {
    let Some(rest) = msg.split("expected").nth(1) else {
        return Vec::new();
    };
    rest.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

fn probe_table() -> Value {
    Value::Table(Table::from_iter([(PROBE.to_string(), Value::Integer(0))]))
}

/// Walks the schema from the top table: every key path the parser accepts, and for each key
/// that takes one of a set of words (an enum, or a tagged table's `kind`), those words.
#[derive(Default)]
struct Schema {
    keys: BTreeSet<String>,
    words: BTreeMap<String, Vec<String>>,
}

impl Schema {
    fn discover() -> Self {
        let mut s = Self::default();
        s.table(&[], None);
        s
    }

    /// The fields of the struct table at `path` (a tagged variant's, when `kind` is given).
    fn table(&mut self, path: &[String], kind: Option<&str>) {
        let mut p = path.to_vec();
        p.push(PROBE.into());
        let msg = message(&p, Value::Integer(0), kind).unwrap_or_default();
        if !msg.contains(&format!("unknown field `{PROBE}`")) {
            // A variant with no fields takes no table body.
            assert!(kind.is_some(), "{path:?}: no field list in {msg:?}");
            return;
        }
        for field in expected_names(&msg).into_iter().filter(|f| f != "kind") {
            let mut p = path.to_vec();
            p.push(field);
            self.field(&p, kind);
        }
    }

    /// The key at `path`, in a table of variant `kind` when one is given.
    fn field(&mut self, path: &[String], kind: Option<&str>) {
        let dotted = path.join(".");
        self.keys.insert(dotted.clone());
        if let Some(form) = untagged().get(dotted.as_str()) {
            if let Some(parse) = form {
                for f in expected_names(&parse(&format!("{PROBE} = 0"))) {
                    self.keys.insert(format!("{dotted}.{f}"));
                }
            }
            return;
        }
        let as_table = message(path, probe_table(), kind).unwrap_or_default();
        if as_table.contains(&format!("unknown field `{PROBE}`")) {
            self.keys.remove(&dotted);
            self.table(path, None);
        } else if as_table.contains("missing field `kind`") {
            self.keys.remove(&dotted);
            let kind = format!("{dotted}.kind");
            self.keys.insert(kind.clone());
            let mut p = path.to_vec();
            p.push("kind".into());
            let variants = expected_names(
                &message(&p, Value::String(PROBE.into()), None)
                    .expect("an unknown kind is rejected"),
            );
            assert!(!variants.is_empty(), "{kind}: no variants found");
            for v in &variants {
                self.table(path, Some(v));
            }
            self.words.insert(kind, variants);
        } else if as_table.contains("untagged") {
            panic!("{dotted} is untagged: say in `untagged()` what it holds");
        } else if let Some(msg) = message(path, Value::String(PROBE.into()), kind)
            && msg.contains(&format!("unknown variant `{PROBE}`"))
        {
            self.words.insert(dotted, expected_names(&msg));
        }
    }
}

/// The documented keys: the first cell of every table row that is a key in backticks, with the
/// whole row's text.
fn documented() -> BTreeMap<String, String> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/case-files.md");
    let text = std::fs::read_to_string(path).expect("docs/case-files.md exists");
    let mut rows = BTreeMap::new();
    for line in text.lines() {
        let Some(row) = line.trim().strip_prefix('|') else {
            continue;
        };
        let first = row.split('|').next().unwrap_or("").trim();
        if let Some(key) = first.strip_prefix('`').and_then(|k| k.strip_suffix('`'))
            && !key.is_empty()
            && key
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '.')
        {
            let previous = rows.insert(key.to_string(), row.to_string());
            assert!(previous.is_none(), "{key} is documented twice");
        }
    }
    rows
}

#[test]
fn the_reference_names_every_key_the_parser_accepts_and_no_other() {
    let schema = Schema::discover();
    let docs = documented();
    let doc_keys: BTreeSet<String> = docs.keys().cloned().collect();
    println!(
        "{} keys accepted, {} documented",
        schema.keys.len(),
        docs.len()
    );
    // The walk must find the schema's depth, not just its top table.
    for k in [
        "fluid.density",
        "particles.shape.radius",
        "numerics.shifting.speed_floor",
    ] {
        assert!(schema.keys.contains(k), "discovery missed {k}");
    }
    let missing: Vec<_> = schema.keys.difference(&doc_keys).collect();
    let unknown: Vec<_> = doc_keys.difference(&schema.keys).collect();
    assert!(
        missing.is_empty() && unknown.is_empty(),
        "accepted but not in docs/case-files.md: {missing:?}; in docs/case-files.md but rejected: {unknown:?}"
    );
}

#[test]
fn the_reference_names_every_word_a_key_accepts() {
    let schema = Schema::discover();
    let docs = documented();
    assert!(schema.words.contains_key("numerics.kernel"));
    assert!(schema.words.contains_key("particles.shape.kind"));
    for (key, words) in &schema.words {
        let row = docs
            .get(key)
            .unwrap_or_else(|| panic!("{key} is not in docs/case-files.md"));
        for w in words {
            assert!(
                row.contains(&format!("\"{w}\"")),
                "{key}: the word \"{w}\" is not on its row of docs/case-files.md"
            );
        }
    }
}

#[test]
fn every_bundled_case_parses_and_validates() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/cases");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let file = meniscus::case::read(&path).unwrap_or_else(|e| panic!("{e}"));
            let ok = match file.dimension {
                2 => file.validate::<2>("case").map(|_| ()),
                3 => file.validate::<3>("case").map(|_| ()),
                d => panic!("{}: dimension {d}", path.display()),
            };
            ok.unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            n += 1;
        }
    }
    assert!(n >= 5, "only {n} bundled cases");
}
