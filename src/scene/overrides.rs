//! Changes to a scene file made at load time, so that a study need not
//! copy scene files: `--set path=value` and `--seed N` of the CLI.
//!
//! The file is first read into its schema ([`SceneFile`]), then taken as a
//! JSON value, changed there and read back into the schema: an override
//! is checked exactly as the same edit in the file would be (unknown
//! fields, types), and the scene is then validated as usual.
//!
//! A path is a dot-separated list of field names and list positions:
//! `guidance.gain`, `uavs.0.speed_mps`, `uavs.north.goal_m` (a list of
//! named bodies is also indexed by name), `generators.1.seed` (the
//! generator's kind may be skipped: `generators.1.Obstacles.seed` is the
//! same). A value is written as in a RON scene (`Fixed(3)`, `(0, 0, 100)`,
//! `true`, `"a name"`, or a bare word for a name) or as JSON.

use serde_json::{Map, Number, Value};

use super::{SceneError, SceneFile};

/// What to change in a scene file before it is validated.
#[derive(Debug, Clone, Default, PartialEq, Eq, Hash)]
pub struct Overrides {
    /// Every generator's seed: the k-th generator (from 0) gets `seed + k`,
    /// so that two generators of one kind do not draw the same numbers.
    pub seed: Option<u64>,
    /// `path=value` assignments, applied in order after `seed`.
    pub set: Vec<String>,
}

impl Overrides {
    /// No change.
    pub fn is_empty(&self) -> bool {
        self.seed.is_none() && self.set.is_empty()
    }
}

/// Applies `overrides` to `file`; `path` names the scene in errors.
pub fn apply(path: &str, file: SceneFile, overrides: &Overrides) -> Result<SceneFile, SceneError> {
    if overrides.is_empty() {
        return Ok(file);
    }
    let err = |what: &str, message: String| SceneError::Override {
        path: path.to_string(),
        what: what.to_string(),
        message,
    };
    let mut value = serde_json::to_value(&file).map_err(|e| err("scene", e.to_string()))?;
    if let Some(seed) = overrides.seed {
        let generators = value
            .get_mut("generators")
            .and_then(Value::as_array_mut)
            .filter(|g| !g.is_empty())
            .ok_or_else(|| {
                err(
                    "--seed",
                    "the scene has no generators to seed (set a listed body's fields with --set)"
                        .into(),
                )
            })?;
        for (k, g) in generators.iter_mut().enumerate() {
            let s = seed
                .checked_add(k as u64)
                .ok_or_else(|| err("--seed", format!("{seed} + {k} is beyond the largest seed")))?;
            *slot(g, "seed").map_err(|m| err("--seed", m))? = Value::from(s);
        }
    }
    for assignment in &overrides.set {
        let (target, text) = assignment.split_once('=').ok_or_else(|| {
            err(
                assignment,
                "expected PATH=VALUE, e.g. guidance.gain=Fixed(3)".into(),
            )
        })?;
        let new = parse_value(text.trim()).map_err(|m| err(assignment, m))?;
        let mut at = &mut value;
        let segments: Vec<&str> = target.trim().split('.').collect();
        if segments.iter().any(|s| s.is_empty()) {
            return Err(err(assignment, "empty field name in the path".into()));
        }
        for seg in segments {
            at = slot(at, seg).map_err(|m| err(assignment, m))?;
        }
        *at = new;
        // each assignment checked on its own, so that an error names it
        serde_json::from_value::<SceneFile>(value.clone())
            .map_err(|e| err(assignment, e.to_string()))?;
    }
    serde_json::from_value(value).map_err(|e| err("--set", e.to_string()))
}

/// The place `seg` names inside `v`, created when it is a field the file
/// left out (its default).
fn slot<'a>(v: &'a mut Value, seg: &str) -> Result<&'a mut Value, String> {
    if v.is_null() {
        // a section the file left out
        *v = Value::Object(Map::new());
    }
    match v {
        Value::Array(items) => {
            let len = items.len();
            if let Ok(i) = seg.parse::<usize>() {
                return items
                    .get_mut(i)
                    .ok_or_else(|| format!("position {i} is past the list's end ({len} items)"));
            }
            items
                .iter_mut()
                .find(|x| x.get("name").and_then(Value::as_str) == Some(seg))
                .ok_or_else(|| format!("no item named `{seg}` in the list ({len} items)"))
        }
        Value::Object(fields) => {
            if fields.contains_key(seg) {
                return Ok(fields.get_mut(seg).expect("present"));
            }
            // an enum variant's fields (`{"Ring": {..}}`): look inside
            let variant = fields.len() == 1
                && fields.iter().next().is_some_and(|(kind, inner)| {
                    kind.starts_with(|c: char| c.is_ascii_uppercase()) && inner.is_object()
                });
            if variant {
                let inner = fields.values_mut().next().expect("one");
                return slot(inner, seg);
            }
            Ok(fields.entry(seg.to_string()).or_insert(Value::Null))
        }
        _ => Err(format!(
            "`{seg}`: the path goes into a value ({v}), not a section"
        )),
    }
}

/// Reads an override's value: JSON, else the scene files' RON notation.
pub fn parse_value(text: &str) -> Result<Value, String> {
    if let Ok(v) = serde_json::from_str::<Value>(text) {
        return Ok(v);
    }
    let mut p = Ron {
        s: text.as_bytes(),
        i: 0,
    };
    let v = p.value()?;
    p.space();
    if p.i < p.s.len() {
        return Err(format!(
            "unexpected `{}` at character {} of the value",
            &text[p.i..],
            p.i + 1
        ));
    }
    Ok(v)
}

/// A small reader of RON values into JSON, as serde's JSON form of the
/// scene schema writes them: `Name(x)` → `{"Name": x}`, `Name(a, b)` →
/// `{"Name": [a, b]}`, `Name(k: v)` and `(k: v)` → objects, `(a, b)` and
/// `[a, b]` → arrays, `Some(x)` → x, `None` → null, a bare word → a string
/// (a unit variant or a name).
struct Ron<'a> {
    s: &'a [u8],
    i: usize,
}

impl Ron<'_> {
    fn space(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_ascii_whitespace() {
            self.i += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.space();
        self.s.get(self.i).copied()
    }

    fn expect(&mut self, c: u8) -> Result<(), String> {
        if self.peek() == Some(c) {
            self.i += 1;
            Ok(())
        } else {
            Err(format!(
                "expected `{}` at character {} of the value",
                c as char,
                self.i + 1
            ))
        }
    }

    fn word(&mut self) -> &str {
        let start = self.i;
        while self.i < self.s.len()
            && (self.s[self.i].is_ascii_alphanumeric() || b"_-+.".contains(&self.s[self.i]))
        {
            self.i += 1;
        }
        std::str::from_utf8(&self.s[start..self.i]).expect("ASCII")
    }

    fn value(&mut self) -> Result<Value, String> {
        match self.peek() {
            None => Err("the value is empty".into()),
            Some(b'"') => self.string(),
            Some(b'[') => {
                self.i += 1;
                let items = self.items(b']')?;
                Ok(Value::Array(items.into_iter().map(|(_, v)| v).collect()))
            }
            Some(b'(') => {
                self.i += 1;
                self.group()
            }
            Some(_) => {
                let at = self.i;
                let w = self.word().to_string();
                if w.is_empty() {
                    return Err(format!("unexpected character at {} of the value", at + 1));
                }
                if w.starts_with(|c: char| c.is_ascii_digit() || c == '-' || c == '+' || c == '.') {
                    return number(&w);
                }
                let named = self.peek() == Some(b'(');
                match (w.as_str(), named) {
                    ("true", false) => Ok(Value::Bool(true)),
                    ("false", false) => Ok(Value::Bool(false)),
                    ("None", false) => Ok(Value::Null),
                    ("inf" | "NaN", false) => Err(format!("`{w}` is not a finite number")),
                    ("Some", true) => {
                        self.i += 1;
                        let v = self.value()?;
                        self.expect(b')')?;
                        Ok(v)
                    }
                    (_, false) => Ok(Value::String(w)),
                    (_, true) => {
                        self.i += 1;
                        let inner = self.group()?;
                        let mut m = Map::new();
                        m.insert(w, inner);
                        Ok(Value::Object(m))
                    }
                }
            }
        }
    }

    /// After `(`: a struct's fields, one value (a newtype), or a tuple.
    fn group(&mut self) -> Result<Value, String> {
        let items = self.items(b')')?;
        if !items.is_empty() && items.iter().all(|(k, _)| k.is_some()) {
            return Ok(Value::Object(
                items
                    .into_iter()
                    .map(|(k, v)| (k.expect("named"), v))
                    .collect(),
            ));
        }
        if items.iter().any(|(k, _)| k.is_some()) {
            return Err("a group mixes named fields and plain values".into());
        }
        let mut values: Vec<Value> = items.into_iter().map(|(_, v)| v).collect();
        Ok(if values.len() == 1 {
            values.pop().expect("one")
        } else {
            Value::Array(values)
        })
    }

    /// Comma-separated items up to `close`, each `value` or `name: value`.
    fn items(&mut self, close: u8) -> Result<Vec<(Option<String>, Value)>, String> {
        let mut out = Vec::new();
        loop {
            if self.peek() == Some(close) {
                self.i += 1;
                return Ok(out);
            }
            let mark = self.i;
            let w = self.word().to_string();
            let key = if !w.is_empty()
                && w.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
                && self.peek() == Some(b':')
            {
                self.i += 1;
                Some(w)
            } else {
                self.i = mark;
                None
            };
            out.push((key, self.value()?));
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(c) if c == close => {}
                _ => {
                    return Err(format!(
                        "expected `,` or `{}` at character {} of the value",
                        close as char,
                        self.i + 1
                    ));
                }
            }
        }
    }

    fn string(&mut self) -> Result<Value, String> {
        // a RON string is a JSON string for what a scene holds
        let start = self.i;
        self.i += 1;
        while self.i < self.s.len() && self.s[self.i] != b'"' {
            self.i += if self.s[self.i] == b'\\' { 2 } else { 1 };
        }
        if self.i >= self.s.len() {
            return Err("a string is not closed".into());
        }
        self.i += 1;
        let text = std::str::from_utf8(&self.s[start..self.i]).map_err(|e| e.to_string())?;
        serde_json::from_str(text).map_err(|e| format!("bad string {text}: {e}"))
    }
}

/// A number, integral ones kept integral (counts and seeds are integers).
fn number(w: &str) -> Result<Value, String> {
    let w = w.strip_prefix('+').unwrap_or(w);
    if let Ok(u) = w.parse::<u64>() {
        return Ok(Value::from(u));
    }
    if let Ok(i) = w.parse::<i64>() {
        return Ok(Value::from(i));
    }
    let x: f64 = w.parse().map_err(|_| format!("`{w}` is not a number"))?;
    Number::from_f64(x)
        .map(Value::Number)
        .ok_or_else(|| format!("`{w}` is not a finite number"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn ron_values_read_as_the_schema_serialises_them() {
        let cases = [
            ("Fixed(3)", json!({"Fixed": 3})),
            ("FromBounds(0.5)", json!({"FromBounds": 0.5})),
            ("(1, -2.5, 3e2)", json!([1, -2.5, 300.0])),
            ("[(1,2,3), (4,5,6)]", json!([[1, 2, 3], [4, 5, 6]])),
            (
                "Ring(uavs: 8, radius_m: 1e3)",
                json!({"Ring": {"uavs": 8, "radius_m": 1000.0}}),
            ),
            ("(a: 1, b: \"x, y\")", json!({"a": 1, "b": "x, y"})),
            ("Some(4)", json!(4)),
            ("None", Value::Null),
            ("true", json!(true)),
            ("north", json!("north")),
            ("{\"Fixed\": 3}", json!({"Fixed": 3})),
        ];
        for (text, want) in cases {
            assert_eq!(parse_value(text).unwrap(), want, "{text}");
        }
        for bad in ["", "Fixed(3", "(a: 1, 2)", "inf", "1 2", "\"open"] {
            assert!(parse_value(bad).is_err(), "{bad} accepted");
        }
    }

    fn scene() -> SceneFile {
        let text = r#"(name: "s", dt_s: 0.01, duration_s: 1.0,
            uavs: [(name: "north", position_m: (0, 0, 0), speed_mps: 100,
                    heading_deg: 0, flight_path_deg: 0, radius_m: 1)],
            generators: [Ring(uavs: 4, radius_m: 1000, speed_mps: 50, seed: 9),
                         Obstacles(count: 2, seed: 3, min_m: (0,0,0), max_m: (1,1,1),
                                   radius_m: (1, 2), speed_mps: (0, 1))])"#;
        let options = ron::Options::default().with_default_extension(
            ron::extensions::Extensions::IMPLICIT_SOME
                | ron::extensions::Extensions::UNWRAP_VARIANT_NEWTYPES,
        );
        options.from_str(text).unwrap()
    }

    fn set(items: &[&str]) -> Overrides {
        Overrides {
            seed: None,
            set: items.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn paths_reach_sections_lists_names_and_variants() {
        let f = apply(
            "s",
            scene(),
            &set(&[
                "guidance.gain=Fixed(3)",
                "uavs.north.speed_mps=120",
                "uavs.0.goal_m=(1, 2, 3)",
                "generators.0.seed=5",
                "generators.1.Obstacles.count=7",
                "dt_s=0.02",
            ]),
        )
        .unwrap();
        let g = f.guidance.unwrap();
        assert_eq!(g.gain, Some(super::super::GainSpec::Fixed(3.0)));
        assert_eq!(f.uavs[0].speed_mps, 120.0);
        assert_eq!(f.uavs[0].goal_m, Some((1.0, 2.0, 3.0)));
        assert_eq!(f.dt_s, 0.02);
        let j = serde_json::to_value(&f.generators).unwrap();
        assert_eq!(j[0]["Ring"]["seed"], 5);
        assert_eq!(j[1]["Obstacles"]["count"], 7);
    }

    #[test]
    fn seed_gives_each_generator_its_own() {
        let o = Overrides {
            seed: Some(40),
            set: vec!["generators.1.seed=2".into()],
        };
        let j = serde_json::to_value(apply("s", scene(), &o).unwrap().generators).unwrap();
        assert_eq!(j[0]["Ring"]["seed"], 40);
        assert_eq!(j[1]["Obstacles"]["seed"], 2, "--set comes after --seed");
    }

    #[test]
    fn bad_overrides_name_the_assignment() {
        for (bad, says) in [
            ("guidance.gian=Fixed(3)", "unknown field `gian`"),
            ("uavs.south.speed_mps=1", "no item named `south`"),
            ("uavs.3.speed_mps=1", "past the list's end"),
            ("dt_s.x=1", "not a section"),
            ("dt_s", "expected PATH=VALUE"),
            ("uavs..name=a", "empty field name"),
            ("generators.0.seed=-1", "invalid value"),
            ("guidance.gain=Fixd(3)", "unknown variant `Fixd`"),
        ] {
            let e = apply("s", scene(), &set(&[bad])).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(says), "{bad}: {e}");
        }
        let mut no_gen = scene();
        no_gen.generators.clear();
        let o = Overrides {
            seed: Some(1),
            set: vec![],
        };
        let e = apply("s", no_gen, &o).unwrap_err().to_string();
        assert!(e.contains("--seed") && e.contains("no generators"), "{e}");
    }
}
