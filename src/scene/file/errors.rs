//! A scene file's errors said in the file's terms, where serde's message would mislead.

use crate::files::{self, LoadError};

/// The error of a scene file serde could not read, said in the file's terms where its shape
/// shows what is wrong: the top level not an object, a node with more than one shape.
pub(super) fn explain(text: &str, origin: &str, e: &serde_json::Error) -> LoadError {
    let fallback = || LoadError::json_in(origin, text, e);
    let Ok(value) = serde_json::from_str::<serde_json::Value>(text) else { return fallback() };
    if !value.is_object() {
        let message = format!("the top level must be an object ({{\"version\": 1, …}}), not {}", json_kind(&value));
        return LoadError::value(origin, message).at_line(1);
    }
    // glTF's JSON: its required "asset" object names the format.
    if value.get("asset").is_some_and(|a| a.get("version").is_some()) {
        let message = "this is a glTF scene (its \"asset\" says so), not an illum scene file: name it .gltf to load \
                       it as one, or place it in a scene file as {\"gltf\": {\"path\": …}}";
        return LoadError::value(origin, message).at_line_of(text, &["asset"]);
    }
    let mut nodes: Vec<&serde_json::Value> =
        value.get("nodes").and_then(|n| n.as_array()).into_iter().flatten().collect();
    while let Some(node) = nodes.pop() {
        if let Some(shape) = node.get("shape").and_then(|s| s.as_object()).filter(|s| s.len() > 1) {
            let name = node.get("name").and_then(|n| n.as_str()).unwrap_or("");
            let keys: Vec<&str> = shape.keys().map(String::as_str).collect();
            let message = format!(
                "node {} has {} shapes ({}): a node has one shape; give the others nodes of their own",
                files::quote(name),
                keys.len(),
                keys.join(", ")
            );
            return LoadError::value(origin, message).at_line(e.line());
        }
        nodes.extend(node.get("children").and_then(|c| c.as_array()).into_iter().flatten());
    }
    fallback()
}

/// What a JSON value is, in the words of someone writing the file.
fn json_kind(value: &serde_json::Value) -> &'static str {
    match value {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "true or false",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "text",
        serde_json::Value::Array(_) => "a list",
        serde_json::Value::Object(_) => "an object",
    }
}
