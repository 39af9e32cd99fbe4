//! Rewrites serde's error messages into the scene format's one shape, `expected X, found Y`,
//! in the words of JSON (object, array, number) rather than Rust (map, sequence, f32).

/// The user-facing form of a serde (or serde_json) error message without its position suffix.
pub fn humanize(msg: &str) -> String {
    if let Some(rest) = msg.strip_prefix("invalid type: ").or_else(|| msg.strip_prefix("invalid value: ")) {
        if let Some((found, expected)) = rest.split_once(", expected ") {
            return format!(
                "expected {}, found {}{}",
                expected_words(expected),
                found_words(found),
                hint(found, expected)
            );
        }
    }
    if let Some(rest) = msg.strip_prefix("invalid length ") {
        if let Some((n, expected)) = rest.split_once(", expected ") {
            // serde lets a struct be written as an array; saying "found 0 elements" to someone
            // who wrote `[]` where an object belongs would only confuse.
            if expected.contains("object") {
                return format!("expected {}, found an array", expected_words(expected));
            }
            return format!("expected {}, found {n} elements", expected_words(expected));
        }
    }
    if let Some(rest) = msg.strip_prefix("unknown variant ") {
        if let Some((found, expected)) = rest.split_once(", ") {
            return format!("expected {}, found \"{}\"", choices(expected), unquote(found));
        }
    }
    if let Some(rest) = msg.strip_prefix("unknown field ") {
        if let Some((found, expected)) = rest.split_once(", ") {
            return format!("expected {}, found unknown field \"{}\"", choices(expected), unquote(found));
        }
    }
    if let Some(rest) = msg.strip_prefix("missing field ") {
        return format!("missing field \"{}\"", unquote(rest));
    }
    if let Some(rest) = msg.strip_prefix("duplicate field ") {
        return format!("duplicate field \"{}\"", unquote(rest));
    }
    msg.replace("EOF", "end of file")
}

/// serde lists choices as "expected one of `a`, `b`", "expected `a` or `b`", "expected `a`" or
/// "there are no fields".
fn choices(s: &str) -> String {
    if let Some(list) = s.strip_prefix("expected one of ") {
        let names: Vec<&str> = list.split(", ").map(unquote).collect();
        format!("one of {}", names.join(", "))
    } else if let Some(one) = s.strip_prefix("expected ") {
        one.split(" or ").map(unquote).collect::<Vec<_>>().join(" or ")
    } else if s.starts_with("there are no") {
        "no fields here".to_string()
    } else {
        s.to_string()
    }
}

/// Why a number that looks right to a person was refused where a whole number belongs: JSON
/// reads `1e9` and `256.0` as floating point, and `5000000000` does not fit in 32 bits.
fn hint(found: &str, expected: &str) -> &'static str {
    let unsigned = matches!(expected, "u8" | "u16" | "u32" | "u64" | "usize");
    let whole = matches!(expected, "u8" | "u16" | "u32" | "u64" | "usize" | "i32" | "i64");
    if let Some(v) = found.strip_prefix("floating point ").and_then(|v| unquote(v).parse::<f64>().ok()) {
        if whole && v.fract() == 0.0 {
            return " (write whole numbers without a decimal point or exponent)";
        }
    }
    if let Some(v) = found.strip_prefix("integer ").and_then(|v| unquote(v).parse::<i128>().ok()) {
        if unsigned && v > u32::MAX as i128 && expected == "u32" {
            return " (at most 4294967295)";
        }
    }
    ""
}

fn unquote(s: &str) -> &str {
    s.trim().trim_start_matches('`').trim_end_matches('`')
}

/// serde's `Unexpected` rendering, in JSON's words: `string "x"` -> `"x"`, `map` -> `an object`.
fn found_words(s: &str) -> String {
    if let Some(v) = s.strip_prefix("floating point ").and_then(|v| unquote(v).parse::<f64>().ok()) {
        // serde writes `1e9` as `1000000000.0` and `1e20` as `1e20`: show it as it was probably written.
        return super::values::show(v);
    }
    for prefix in ["boolean ", "integer ", "floating point "] {
        if let Some(v) = s.strip_prefix(prefix) {
            return unquote(v).to_string();
        }
    }
    if let Some(v) = s.strip_prefix("string ") {
        return v.to_string();
    }
    match s {
        "map" => "an object".into(),
        "sequence" => "an array".into(),
        "unit value" | "unit" | "null" => "null".into(),
        other => other.to_string(),
    }
}

/// serde's `Expected` rendering for derived and std types, in JSON's words.
fn expected_words(s: &str) -> String {
    match s {
        "a sequence" => "an array".into(),
        "a map" => "an object".into(),
        "f32" | "f64" => "a number".into(),
        "u8" | "u16" | "u32" | "u64" | "usize" => "a whole number >= 0".into(),
        "i32" | "i64" => "a whole number".into(),
        "unit" => "null".into(),
        other if other.starts_with("struct ") => "an object".into(),
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::humanize;

    #[test]
    fn rewrites_each_serde_shape() {
        let cases = [
            ("invalid type: string \"x\", expected a number", "expected a number, found \"x\""),
            ("invalid type: map, expected a sequence", "expected an array, found an object"),
            ("invalid type: integer `3`, expected a boolean", "expected a boolean, found 3"),
            ("invalid value: integer `-1`, expected u32", "expected a whole number >= 0, found -1"),
            ("invalid type: floating point `1.5`, expected u32", "expected a whole number >= 0, found 1.5"),
            ("invalid type: null, expected a string", "expected a string, found null"),
            ("invalid type: sequence, expected struct RawLight", "expected an object, found an array"),
            (
                "unknown variant `sun`, expected one of `point`, `spot`, `directional`",
                "expected one of point, spot, directional, found \"sun\"",
            ),
            ("unknown variant `x`, expected `fxaa`", "expected fxaa, found \"x\""),
            ("unknown variant `x`, expected `classic` or `color`", "expected classic or color, found \"x\""),
            (
                "unknown field `colour`, expected one of `a`, `b`",
                "expected one of a, b, found unknown field \"colour\"",
            ),
            ("unknown field `z`, there are no fields", "expected no fields here, found unknown field \"z\""),
            ("missing field `type`", "missing field \"type\""),
            ("duplicate field `name`", "duplicate field \"name\""),
            ("invalid length 2, expected an array of 3", "expected an array of 3, found 2 elements"),
            ("trailing comma", "trailing comma"),
            ("invalid length 0, expected a light (an object)", "expected a light (an object), found an array"),
            ("EOF while parsing a value", "end of file while parsing a value"),
        ];
        for (from, to) in cases {
            assert_eq!(humanize(from), to, "from {from:?}");
        }
    }
}
