//! MCAP run logs of JSON messages (viewable in Foxglove): one schema per channel, inferred
//! from every message the channel carries, zstd-compressed chunks.

use crate::JobError;
use std::collections::BTreeMap;
use std::io::Cursor;

fn err(e: mcap::McapError) -> JobError {
    JobError::failed(format!("mcap: {e}"))
}

/// An MCAP file being built in memory.
pub(crate) struct JsonMcap {
    w: mcap::Writer<Cursor<Vec<u8>>>,
}

impl JsonMcap {
    /// A new log with one metadata record `name` (e.g. the config texts).
    pub fn new(name: &str, metadata: BTreeMap<String, String>) -> Result<Self, JobError> {
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(Cursor::new(Vec::new()))
            .map_err(err)?;
        w.write_metadata(&mcap::records::Metadata {
            name: name.into(),
            metadata,
        })
        .map_err(err)?;
        Ok(Self { w })
    }

    /// One channel `topic` of `msgs` (log time in ns, message); nothing for no messages.
    pub fn channel(
        &mut self,
        schema: &str,
        topic: &str,
        msgs: &[(u64, serde_json::Value)],
    ) -> Result<(), JobError> {
        if msgs.is_empty() {
            return Ok(());
        }
        let sid = self
            .w
            .add_schema(
                schema,
                "jsonschema",
                json_schema_of_all(msgs.iter().map(|(_, v)| v)).as_bytes(),
            )
            .map_err(err)?;
        let ch = self
            .w
            .add_channel(sid, topic, "json", &BTreeMap::new())
            .map_err(err)?;
        for (k, (ns, v)) in msgs.iter().enumerate() {
            let data = serde_json::to_vec(v).map_err(|e| JobError::failed(e.to_string()))?;
            self.w
                .write_to_known_channel(
                    &mcap::records::MessageHeader {
                        channel_id: ch,
                        sequence: k as u32,
                        log_time: *ns,
                        publish_time: *ns,
                    },
                    &data,
                )
                .map_err(err)?;
        }
        Ok(())
    }

    /// The finished file's bytes.
    pub fn finish(mut self) -> Result<Vec<u8>, JobError> {
        self.w.finish().map_err(err)?;
        Ok(self.w.into_inner().into_inner())
    }
}

/// The JSON schema of a channel, inferred over every message it carries: objects with their
/// properties, arrays with their items, numbers, booleans, strings and nulls, with a field's
/// types united over the messages (a field that is sometimes null is `["number", "null"]`).
/// Foxglove plots from these types, so they must describe the messages exactly; the tests
/// validate every message of the written files against its channel's schema.
pub(crate) fn json_schema_of_all<'a>(
    msgs: impl IntoIterator<Item = &'a serde_json::Value>,
) -> String {
    let mut schema = serde_json::Value::Null;
    for m in msgs {
        let s = infer_schema(m);
        schema = if schema.is_null() {
            s
        } else {
            merge_schema(schema, s)
        };
    }
    schema.to_string()
}

fn infer_schema(v: &serde_json::Value) -> serde_json::Value {
    use serde_json::{json, Value};
    match v {
        Value::Null => json!({ "type": "null" }),
        Value::Bool(_) => json!({ "type": "boolean" }),
        Value::Number(_) => json!({ "type": "number" }),
        Value::String(_) => json!({ "type": "string" }),
        Value::Array(a) => {
            let mut items = Value::Null;
            for x in a {
                let s = infer_schema(x);
                items = if items.is_null() {
                    s
                } else {
                    merge_schema(items, s)
                };
            }
            if items.is_null() {
                json!({ "type": "array" })
            } else {
                json!({ "type": "array", "items": items })
            }
        }
        Value::Object(o) => {
            let props: serde_json::Map<String, Value> = o
                .iter()
                .map(|(k, x)| {
                    let mut s = infer_schema(x);
                    if let (Some(u), Value::Object(m)) = (unit_of(k), &mut s) {
                        m.insert("description".into(), format!("{k}, {u}").into());
                    }
                    (k.clone(), s)
                })
                .collect();
            json!({ "type": "object", "properties": props })
        }
    }
}

fn schema_types(s: &serde_json::Value) -> Vec<String> {
    match &s["type"] {
        serde_json::Value::String(t) => vec![t.clone()],
        serde_json::Value::Array(a) => a
            .iter()
            .filter_map(|t| t.as_str().map(String::from))
            .collect(),
        _ => Vec::new(),
    }
}

fn merge_schema(a: serde_json::Value, b: serde_json::Value) -> serde_json::Value {
    let mut types = schema_types(&a);
    for t in schema_types(&b) {
        if !types.contains(&t) {
            types.push(t);
        }
    }
    let mut out = serde_json::Map::new();
    out.insert(
        "type".into(),
        if types.len() == 1 {
            types[0].clone().into()
        } else {
            types.into_iter().map(serde_json::Value::from).collect()
        },
    );
    let (pa, pb) = (a.get("properties").cloned(), b.get("properties").cloned());
    if pa.is_some() || pb.is_some() {
        let mut props = pa.and_then(|p| p.as_object().cloned()).unwrap_or_default();
        for (k, v) in pb.and_then(|p| p.as_object().cloned()).unwrap_or_default() {
            let merged = match props.remove(&k) {
                Some(old) => merge_schema(old, v),
                None => v,
            };
            props.insert(k, merged);
        }
        out.insert("properties".into(), props.into());
    }
    match (a.get("items").cloned(), b.get("items").cloned()) {
        (Some(x), Some(y)) => {
            out.insert("items".into(), merge_schema(x, y));
        }
        (Some(x), None) | (None, Some(x)) => {
            out.insert("items".into(), x);
        }
        (None, None) => {}
    }
    out.into()
}

/// Unit of a field named with an SI suffix (`altitude_m`, `speed_m_s`, `peak_heat_flux_w_cm2`),
/// for the schema's description: Foxglove shows it beside the field.
fn unit_of(name: &str) -> Option<&'static str> {
    const UNITS: [(&str, &str); 20] = [
        ("_w_cm2", "W/cm²"),
        ("_j_cm2", "J/cm²"),
        ("_m_s2", "m/s²"),
        ("_kg_s", "kg/s"),
        ("_kg_m3", "kg/m³"),
        ("_rad_s", "rad/s"),
        ("_m_s", "m/s"),
        ("_m2", "m²"),
        ("_m3", "m³"),
        ("_pa", "Pa"),
        ("_kg", "kg"),
        ("_deg", "deg"),
        ("_rad", "rad"),
        ("_n", "N"),
        ("_w", "W"),
        ("_j", "J"),
        ("_k", "K"),
        ("_g", "g (Earth gravities)"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    UNITS
        .iter()
        .find(|(suffix, _)| name.ends_with(suffix))
        .map(|(_, u)| *u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_name_the_unit_of_every_suffixed_field() {
        let msg = serde_json::json!({
            "altitude_m": 1.0, "speed_m_s": 2.0, "peak_heat_flux_w_cm2": 3.0,
            "thrust_n": 4.0, "phase": 1, "what": "ground"
        });
        let s: serde_json::Value = serde_json::from_str(&json_schema_of_all([&msg])).unwrap();
        let d = |k: &str| s["properties"][k]["description"].as_str().map(String::from);
        assert_eq!(d("altitude_m").as_deref(), Some("altitude_m, m"));
        assert_eq!(d("speed_m_s").as_deref(), Some("speed_m_s, m/s"));
        assert_eq!(
            d("peak_heat_flux_w_cm2").as_deref(),
            Some("peak_heat_flux_w_cm2, W/cm²")
        );
        assert_eq!(d("thrust_n").as_deref(), Some("thrust_n, N"));
        assert_eq!(d("phase"), None);
        assert_eq!(s["properties"]["what"]["type"], "string");
    }
}
