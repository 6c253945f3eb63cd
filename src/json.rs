//! Reading JSON input files with errors that name the file and the JSON path.
//!
//! serde's own messages for `deny_unknown_fields` or a wrong type carry a line and column but
//! not the path; `serde_path_to_error` adds the path (`/vsa/springs`), so the user sees both.

use std::path::Path;

use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::error::{Error, InputError, Result};

/// The largest input file read (specs, vehicles, `.tir` files, design points) \[bytes\]:
/// far above any real one, small enough that a wrong path (`/dev/zero`) fails at once.
pub const MAX_INPUT_BYTES: u64 = 64 << 20;

/// Read an input file to a string, naming the file on failure. Only regular files are read
/// (a FIFO or a device would block or never end), and at most [`MAX_INPUT_BYTES`].
pub fn read_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let file_name = path.display().to_string();
    let meta = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if !meta.is_file() {
        return Err(Error::input(
            file_name,
            "",
            "expected a regular file, found a folder, device or pipe",
        ));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(Error::input(
            file_name,
            "",
            format!(
                "expected at most {} MiB, found a file of {} bytes",
                MAX_INPUT_BYTES >> 20,
                meta.len()
            ),
        ));
    }
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut text = String::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| Error::io(path, e))?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(Error::input(
            file_name,
            "",
            format!("expected at most {} MiB", MAX_INPUT_BYTES >> 20),
        ));
    }
    Ok(text)
}

/// Read standard input to a string (at most [`MAX_INPUT_BYTES`]), for an input given as `-`.
pub fn read_stdin() -> Result<String> {
    use std::io::Read;
    let mut text = String::new();
    std::io::stdin()
        .lock()
        .take(MAX_INPUT_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(|e| Error::io("<stdin>", e))?;
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(Error::input(
            "<stdin>",
            "",
            format!("expected at most {} MiB", MAX_INPUT_BYTES >> 20),
        ));
    }
    Ok(text)
}

/// Parse JSON text into an untyped document (syntax errors name line and column). A key
/// given twice in one object is refused, naming both (serde_json would keep the last one
/// silently).
pub fn parse_value(text: &str, file: &str) -> Result<Value> {
    let value: Value = serde_json::from_str(text).map_err(|e| {
        Error::input(
            file,
            format!("line {}, column {}", e.line(), e.column()),
            format!("invalid JSON: {e}"),
        )
    })?;
    let mut deserializer = serde_json::Deserializer::from_str(text);
    if let Err(e) = serde_path_to_error::deserialize::<_, UniqueKeys>(&mut deserializer) {
        let parent = pointer_of(e.path());
        return Err(Error::input(
            file,
            parent,
            strip_position(&e.inner().to_string()),
        ));
    }
    Ok(value)
}

/// A JSON value whose objects have unique keys (checked while deserialising, nothing kept).
struct UniqueKeys;

impl<'de> serde::Deserialize<'de> for UniqueKeys {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(UniqueKeysVisitor)
    }
}

struct UniqueKeysVisitor;

impl<'de> serde::de::Visitor<'de> for UniqueKeysVisitor {
    type Value = UniqueKeys;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, _: bool) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_i64<E>(self, _: i64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_u64<E>(self, _: u64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_f64<E>(self, _: f64) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_str<E>(self, _: &str) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_unit<E>(self) -> Result<UniqueKeys, E> {
        Ok(UniqueKeys)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<UniqueKeys, A::Error> {
        while seq.next_element::<UniqueKeys>()?.is_some() {}
        Ok(UniqueKeys)
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<UniqueKeys, A::Error> {
        let mut seen = std::collections::BTreeSet::new();
        while let Some(key) = map.next_key::<String>()? {
            if !seen.insert(key.clone()) {
                return Err(serde::de::Error::custom(format!(
                    "expected each key once, found \"{key}\" twice in this object"
                )));
            }
            map.next_value::<UniqueKeys>()?;
        }
        Ok(UniqueKeys)
    }
}

/// Read a JSON file into an untyped document.
pub fn read_value(path: &Path) -> Result<Value> {
    let text = read_text(path)?;
    parse_value(&text, &path.display().to_string())
}

/// Deserialize a typed structure from an untyped document; the error names the JSON pointer
/// of the offending entry, what was expected and what was found.
///
/// An unknown key or variant gets the nearest expected name as a hint (`unknown field
/// \`sprng\`, expected one of …; did you mean \`spring\`?`).
pub fn from_value<T: DeserializeOwned>(value: &Value, file: &str) -> Result<T, InputError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let pointer = pointer_of(e.path());
        let message = strip_position(&e.inner().to_string());
        InputError::new(file, pointer, with_suggestion(message))
    })
}

/// serde's "unknown field \`x\`, expected one of \`a\`, \`b\`" (or "unknown variant …") with
/// "; did you mean \`a\`?" added when an expected name is near \`x\`.
fn with_suggestion(message: String) -> String {
    let Some(rest) = ["unknown field `", "unknown variant `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
    else {
        return message;
    };
    let mut names = rest.split('`').step_by(2);
    let Some(found) = names.next() else {
        return message;
    };
    let expected: Vec<&str> = names.collect();
    if expected.len() < 2 {
        return message; // serde already names the one expected name
    }
    match nearest(found, &expected) {
        Some(near) => format!("{message}; did you mean `{near}`?"),
        None => message,
    }
}

/// The field names serde expects for the struct `T` (after renames), read from its derived
/// `Deserialize` without any input: for reporting every unknown key of an object at once.
/// Empty for a type that is not a struct.
pub fn struct_fields<T: DeserializeOwned>() -> &'static [&'static str] {
    let mut fields = None;
    let _ = T::deserialize(FieldProbe(&mut fields));
    fields.unwrap_or(&[])
}

/// A deserializer that only records the field list a struct asks it for.
struct FieldProbe<'a>(&'a mut Option<&'static [&'static str]>);

impl<'de> serde::Deserializer<'de> for FieldProbe<'_> {
    type Error = serde::de::value::Error;

    fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(serde::de::Error::custom("probe"))
    }

    fn deserialize_struct<V: serde::de::Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Self::Error> {
        *self.0 = Some(fields);
        Err(serde::de::Error::custom("probe"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// The name of `known` closest to `name` (edit distance, a swap of two neighbouring
/// letters counting as one edit, at most a third of its length), for "did you mean" hints.
pub fn nearest<'k>(name: &str, known: &[&'k str]) -> Option<&'k str> {
    // Optimal string alignment distance over three rows of the edit table.
    let distance = |a: &str, b: &str| {
        let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
        let mut before: Vec<usize> = vec![0; b.len() + 1];
        let mut last: Vec<usize> = (0..=b.len()).collect();
        for i in 1..=a.len() {
            let mut row = vec![i; b.len() + 1];
            for j in 1..=b.len() {
                let cost = usize::from(a[i - 1] != b[j - 1]);
                row[j] = (last[j - 1] + cost).min(last[j] + 1).min(row[j - 1] + 1);
                if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                    row[j] = row[j].min(before[j - 2] + 1);
                }
            }
            before = std::mem::replace(&mut last, row);
        }
        last[b.len()]
    };
    known
        .iter()
        .map(|k| (distance(name, k), *k))
        .filter(|&(d, _)| d <= name.chars().count().max(3) / 3)
        .min()
        .map(|(_, k)| k)
}

/// Render a serde path (`vsa.springs`, `couplings[2].at`) as a JSON pointer.
fn pointer_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } => out.push_str(&format!("/{}", escape_pointer(key))),
            Segment::Enum { variant } => out.push_str(&format!("/{}", escape_pointer(variant))),
            Segment::Unknown => out.push_str("/?"),
        }
    }
    if out.is_empty() { "/".to_string() } else { out }
}

/// Escape one JSON-pointer token (RFC 6901).
pub fn escape_pointer(token: &str) -> String {
    token.replace('~', "~0").replace('/', "~1")
}

/// serde_json appends " at line L column C" (meaningless for a `Value` source); drop it.
fn strip_position(message: &str) -> String {
    match message.rfind(" at line ") {
        Some(i) => message[..i].to_string(),
        None => message.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Inner {
        rate: f64,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Outer {
        items: Vec<Inner>,
    }

    #[test]
    fn errors_carry_the_json_pointer() {
        let value: Value = serde_json::json!({"items": [{"rate": 1.0}, {"rate": "x"}]});
        let err = from_value::<Outer>(&value, "f.json").unwrap_err();
        assert_eq!(err.location, "/items/1/rate");
        assert!(err.message.contains("expected f64"), "{}", err.message);

        let value: Value = serde_json::json!({"items": [], "extra": 1});
        let err = from_value::<Outer>(&value, "f.json").unwrap_err();
        assert!(
            err.message.contains("unknown field `extra`"),
            "{}",
            err.message
        );
    }

    #[test]
    fn unknown_keys_get_the_nearest_expected_name() {
        let value: Value = serde_json::json!({"itemz": []});
        let err = from_value::<Outer>(&value, "f.json").unwrap_err();
        assert_eq!(err.message, "unknown field `itemz`, expected `items`");
        assert_eq!(
            with_suggestion("unknown variant `swep`, expected one of `sweep`, `pareto`".into()),
            "unknown variant `swep`, expected one of `sweep`, `pareto`; did you mean `sweep`?"
        );
        let value: Value = serde_json::json!({"items": [{"rate": 1.0, "colour": 2}]});
        let err = from_value::<Outer>(&value, "f.json").unwrap_err();
        assert_eq!(err.message, "unknown field `colour`, expected `rate`");
        assert_eq!(struct_fields::<Outer>(), ["items"]);
        assert_eq!(struct_fields::<Inner>(), ["rate"]);
        assert!(struct_fields::<Vec<f64>>().is_empty());
    }

    #[test]
    fn duplicate_keys_are_refused_with_their_object() {
        let err = parse_value(r#"{"a": {"b": 1, "b": 2}}"#, "d.json").unwrap_err();
        let text = err.to_string();
        assert!(
            text.starts_with("d.json: /a: expected each key once"),
            "{text}"
        );
        assert!(text.contains("\"b\" twice"), "{text}");
        assert!(parse_value(r#"{"a": [{"b": 1}, {"b": 2}]}"#, "d.json").is_ok());
    }

    #[test]
    fn nearest_names() {
        let known = ["wheel_lift_margin", "ride_frequency_hz", "max_roll_deg"];
        assert_eq!(
            nearest("wheel_lift_margn", &known),
            Some("wheel_lift_margin")
        );
        assert_eq!(nearest("ride_frequency", &known), Some("ride_frequency_hz"));
        assert_eq!(nearest("banana", &known), None);
        assert_eq!(nearest("gird", &["grid", "values"]), Some("grid"));
        assert_eq!(nearest("nmae", &["name", "path"]), Some("name"));
    }

    #[test]
    fn syntax_errors_name_line_and_column() {
        let err = parse_value("{\n  \"a\": ,\n}", "g.json").unwrap_err();
        assert!(
            err.to_string().starts_with("g.json: line 2, column"),
            "{err}"
        );
    }
}

/// Replace the value at `pointer` (RFC 6901) in `document` by `value`.
///
/// The pointer must address an existing entry: patches change a document, they never add
/// keys (a typo in a pointer must fail, not silently create a field that nothing reads).
/// Returns a sentence saying what is wrong otherwise.
pub fn set_pointer(
    document: &mut Value,
    pointer: &str,
    value: Value,
) -> std::result::Result<(), String> {
    if !pointer.starts_with('/') {
        return Err(format!(
            "expected a JSON pointer starting with '/', found '{pointer}'"
        ));
    }
    match document.pointer_mut(pointer) {
        Some(slot) => {
            *slot = value;
            Ok(())
        }
        None => Err(format!(
            "JSON pointer '{pointer}' does not address an entry of the document"
        )),
    }
}

/// Replace the number at `pointer` by `value`; the entry must exist and be a number.
pub fn set_number(
    document: &mut Value,
    pointer: &str,
    value: f64,
) -> std::result::Result<(), String> {
    match document.pointer(pointer) {
        Some(Value::Number(_)) => {}
        Some(other) => {
            return Err(format!(
                "JSON pointer '{pointer}' addresses a {}, expected a number",
                kind_of(other)
            ));
        }
        None => {
            return set_pointer(document, pointer, Value::Null);
        }
    }
    let number = serde_json::Number::from_f64(value)
        .ok_or_else(|| format!("value for '{pointer}' must be finite, found {value}"))?;
    set_pointer(document, pointer, Value::Number(number))
}

/// A JSON value's kind in words, for messages.
pub fn kind_of(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

#[cfg(test)]
mod patch_tests {
    use super::*;

    #[test]
    fn patches_existing_numbers_only() {
        let mut doc = serde_json::json!({"spring": {"rate_n_per_m": 40000}, "hp": {"a": [0.1, 0.2]}, "s": "x"});
        set_number(&mut doc, "/spring/rate_n_per_m", 5.0).unwrap();
        set_number(&mut doc, "/hp/a/1", 0.3).unwrap();
        assert_eq!(doc["spring"]["rate_n_per_m"], 5.0);
        assert_eq!(doc["hp"]["a"][1], 0.3);
        assert!(
            set_number(&mut doc, "/spring/rate", 1.0)
                .unwrap_err()
                .contains("does not address")
        );
        assert!(
            set_number(&mut doc, "/s", 1.0)
                .unwrap_err()
                .contains("addresses a string")
        );
        assert!(
            set_number(&mut doc, "spring", 1.0)
                .unwrap_err()
                .contains("starting with '/'")
        );
        assert!(
            set_number(&mut doc, "/hp/a/0", f64::NAN)
                .unwrap_err()
                .contains("finite")
        );
    }
}

/// Parse a command-line assignment `POINTER=VALUE`. The value is read as JSON when it parses
/// (`40000`, `"x"`, `true`, `[0.1, 0.2]`) and as a plain string otherwise (`switching`).
pub fn parse_assignment(text: &str) -> std::result::Result<(String, Value), String> {
    let (pointer, value) = text
        .split_once('=')
        .ok_or_else(|| format!("expected POINTER=VALUE, found '{text}'"))?;
    if !pointer.starts_with('/') {
        return Err(format!(
            "expected a JSON pointer starting with '/', found '{pointer}'"
        ));
    }
    let value = serde_json::from_str(value).unwrap_or_else(|_| Value::String(value.to_string()));
    Ok((pointer.to_string(), value))
}
