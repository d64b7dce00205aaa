//! The committed JSON Schema of scene files (`docs/scene.schema.json`) is
//! the one the schema types generate, and it describes what the loader
//! reads: every scene in `scenes/` conforms to it, and edits the loader
//! refuses (an unknown field, a missing one, a wrong type) do not.
//! Regenerate with `PN_AVOID_BLESS=1 cargo test --release --test scene_json_schema`.

use serde_json::{Value, json};

/// A validator for the part of JSON Schema that schemars writes for these
/// types: `$ref`, `type`, `properties`, `required`,
/// `additionalProperties: false`, `items`, `prefixItems`, `minItems`,
/// `maxItems`, `minimum`, `oneOf`, `anyOf`.
fn conforms(schema: &Value, root: &Value, v: &Value) -> Result<(), String> {
    if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
        let name = r.strip_prefix("#/$defs/").expect("a local ref");
        return conforms(&root["$defs"][name], root, v);
    }
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let ok = types.iter().any(|t| match *t {
            "null" => v.is_null(),
            "boolean" => v.is_boolean(),
            "integer" => v.is_u64() || v.is_i64(),
            "number" => v.is_number(),
            "string" => v.is_string(),
            "array" => v.is_array(),
            "object" => v.is_object(),
            _ => false,
        });
        if !ok {
            return Err(format!("{v} is not of type {t}"));
        }
    }
    if let (Some(min), Some(x)) = (schema.get("minimum").and_then(Value::as_f64), v.as_f64())
        && x < min
    {
        return Err(format!("{x} < {min}"));
    }
    if let Some(o) = v.as_object() {
        let props = schema.get("properties").and_then(Value::as_object);
        for r in schema["required"].as_array().into_iter().flatten() {
            let r = r.as_str().unwrap();
            if !o.contains_key(r) {
                return Err(format!("missing `{r}`"));
            }
        }
        for (k, x) in o {
            match props.and_then(|p| p.get(k)) {
                Some(s) => conforms(s, root, x).map_err(|e| format!("{k}: {e}"))?,
                None if schema.get("additionalProperties") == Some(&json!(false)) => {
                    return Err(format!("unknown `{k}`"));
                }
                None => {}
            }
        }
    }
    if let Some(a) = v.as_array() {
        let n = a.len() as u64;
        if schema
            .get("minItems")
            .and_then(Value::as_u64)
            .is_some_and(|m| n < m)
            || schema
                .get("maxItems")
                .and_then(Value::as_u64)
                .is_some_and(|m| n > m)
        {
            return Err(format!("{n} items"));
        }
        let prefix = schema.get("prefixItems").and_then(Value::as_array);
        for (i, x) in a.iter().enumerate() {
            let s = prefix.and_then(|p| p.get(i)).or(schema.get("items"));
            if let Some(s) = s {
                conforms(s, root, x).map_err(|e| format!("[{i}]: {e}"))?;
            }
        }
    }
    if let Some(alts) = schema.get("oneOf").and_then(Value::as_array) {
        let n = alts.iter().filter(|s| conforms(s, root, v).is_ok()).count();
        if n != 1 {
            return Err(format!("{v} matches {n} of oneOf's {}", alts.len()));
        }
    }
    if let Some(alts) = schema.get("anyOf").and_then(Value::as_array)
        && !alts.iter().any(|s| conforms(s, root, v).is_ok())
    {
        return Err(format!("{v} matches none of anyOf"));
    }
    Ok(())
}

fn committed() -> Value {
    serde_json::from_str(&std::fs::read_to_string("docs/scene.schema.json").unwrap()).unwrap()
}

#[test]
fn the_committed_schema_is_the_generated_one() {
    let generated = pn_avoid::scene::json_schema();
    if std::env::var_os("PN_AVOID_BLESS").is_some() {
        let text = serde_json::to_string_pretty(&generated).unwrap() + "\n";
        std::fs::write("docs/scene.schema.json", text).unwrap();
    }
    assert_eq!(
        committed(),
        generated,
        "docs/scene.schema.json is stale: PN_AVOID_BLESS=1 regenerates it"
    );
    assert_eq!(generated["additionalProperties"], json!(false));
}

#[test]
fn every_scene_conforms_and_refused_edits_do_not() {
    let schema = committed();
    let mut n = 0;
    for entry in std::fs::read_dir("scenes").unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let file = pn_avoid::scene::parse_file(&path.display().to_string(), &text).unwrap();
        let v = serde_json::to_value(&file).unwrap();
        conforms(&schema, &schema, &v).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        n += 1;
    }
    assert!(n >= 10, "only {n} scenes");
    let good: Value =
        serde_json::from_str(&std::fs::read_to_string("scenes/head_on.json").unwrap()).unwrap();
    conforms(&schema, &schema, &good).unwrap();
    type Edit = (&'static str, fn(&mut Value));
    let edits: [Edit; 6] = [
        ("unknown field", |v| v["colour"] = json!("red")),
        ("missing field", |v| {
            v.as_object_mut().unwrap().remove("dt_s");
        }),
        ("wrong type", |v| v["uavs"][0]["speed_mps"] = json!("fast")),
        ("short tuple", |v| {
            v["uavs"][0]["position_m"] = json!([0, 0])
        }),
        ("unknown variant", |v| {
            v["guidance"]["gain"] = json!({"Fixd": 3})
        }),
        (
            "negative count",
            |v| {
                v["generators"] =
                    json!([{"Ring": {"uavs": -1, "radius_m": 1.0, "speed_mps": 1.0, "seed": 1}}])
            },
        ),
    ];
    for (what, edit) in edits {
        let mut v = good.clone();
        edit(&mut v);
        assert!(conforms(&schema, &schema, &v).is_err(), "{what}: conforms");
        let text = serde_json::to_string(&v).unwrap();
        assert!(
            pn_avoid::scene::parse("x.json", &text).is_err(),
            "{what}: the loader reads it"
        );
    }
}
