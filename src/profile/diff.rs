//! Two `piazza profile --json` reports side by side: each pass's median and p95 before and
//! after, the change, and whether it is beyond the run-to-run spread the samples show (each
//! run's p95 minus its median, added): a change inside that is noise on this machine. A CI
//! fails on a regression past a threshold (`piazza profile-diff --threshold PCT`).

use super::report::Stat;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

/// A report that cannot be compared, naming the file and what is wrong where.
#[derive(Debug, thiserror::Error)]
pub enum DiffError {
    #[error("{file}: cannot read: {source}")]
    Read { file: String, source: std::io::Error },
    #[error("{file}:{line}:{column}: not JSON: {message}")]
    Json { file: String, line: usize, column: usize, message: String },
    #[error("{file}: {path}: {problem} (is it `piazza profile --json` output?)")]
    Shape { file: String, path: String, problem: String },
}

/// One pass (or the whole frame, `frame`) in both reports; `None` where a report lacks it.
#[derive(Clone, Debug, PartialEq)]
pub struct PassDelta {
    pub name: String,
    pub before: Option<Stat>,
    pub after: Option<Stat>,
}

impl PassDelta {
    /// After over before, minus one (`None` unless both have the pass and before is above 0).
    pub fn change(&self) -> Option<f64> {
        match (self.before, self.after) {
            (Some(b), Some(a)) if b.median_ms > 0.0 => Some(a.median_ms / b.median_ms - 1.0),
            _ => None,
        }
    }

    /// The run-to-run spread: each run's p95 above its median, added.
    pub fn spread_ms(&self) -> f64 {
        let spread = |s: Option<Stat>| s.map_or(0.0, |s| (s.p95_ms - s.median_ms).max(0.0));
        spread(self.before) + spread(self.after)
    }

    /// Whether the medians differ by more than the spread.
    pub fn beyond_spread(&self) -> bool {
        match (self.before, self.after) {
            (Some(b), Some(a)) => (a.median_ms - b.median_ms).abs() > self.spread_ms(),
            _ => false,
        }
    }

    /// Slower by more than `threshold_pct` percent and beyond the spread.
    pub fn regressed(&self, threshold_pct: f64) -> bool {
        self.beyond_spread() && self.change().is_some_and(|c| c * 100.0 > threshold_pct)
    }
}

/// Reads a `profile --json` report.
pub fn load(path: &Path) -> Result<Value, DiffError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| DiffError::Read { file: file.clone(), source })?;
    serde_json::from_str(&text).map_err(|e| DiffError::Json {
        file,
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })
}

fn stat_at(file: &str, path: &str, v: &Value, prefix: &str) -> Result<Stat, DiffError> {
    let field = |name: &str| {
        v.get(format!("{prefix}{name}")).and_then(Value::as_f64).filter(|x| x.is_finite()).ok_or_else(|| {
            DiffError::Shape {
                file: file.into(),
                path: format!("{path}.{prefix}{name}"),
                problem: "no finite number".into(),
            }
        })
    };
    Ok(Stat { median_ms: field("median_ms")?, p95_ms: field("p95_ms")?, max_ms: field("max_ms")? })
}

/// The frame's and every pass's statistics, in the report's order (children after their parent).
fn passes(file: &str, report: &Value) -> Result<Vec<(String, Stat)>, DiffError> {
    let mut out = vec![("frame".to_string(), stat_at(file, "$", report, "frame_")?)];
    fn walk(file: &str, path: &str, list: &Value, out: &mut Vec<(String, Stat)>) -> Result<(), DiffError> {
        let Some(list) = list.as_array() else {
            return Err(DiffError::Shape { file: file.into(), path: path.into(), problem: "not a list".into() });
        };
        for (i, pass) in list.iter().enumerate() {
            let here = format!("{path}[{i}]");
            let name = pass.get("name").and_then(Value::as_str).ok_or_else(|| DiffError::Shape {
                file: file.into(),
                path: format!("{here}.name"),
                problem: "no name".into(),
            })?;
            out.push((name.to_string(), stat_at(file, &here, pass, "")?));
            if let Some(children) = pass.get("children") {
                walk(file, &format!("{here}.children"), children, out)?;
            }
        }
        Ok(())
    }
    let list = report.get("passes").ok_or_else(|| DiffError::Shape {
        file: file.into(),
        path: "$.passes".into(),
        problem: "missing".into(),
    })?;
    walk(file, "$.passes", list, &mut out)?;
    Ok(out)
}

/// Every pass of either report, before's order first, then passes only `after` has.
pub fn diff(before: (&str, &Value), after: (&str, &Value)) -> Result<Vec<PassDelta>, DiffError> {
    let (b, a) = (passes(before.0, before.1)?, passes(after.0, after.1)?);
    let mut out: Vec<PassDelta> = b
        .iter()
        .map(|(name, s)| PassDelta {
            name: name.clone(),
            before: Some(*s),
            after: a.iter().find(|(n, _)| n == name).map(|(_, s)| *s),
        })
        .collect();
    for (name, s) in &a {
        if !b.iter().any(|(n, _)| n == name) {
            out.push(PassDelta { name: name.clone(), before: None, after: Some(*s) });
        }
    }
    Ok(out)
}

/// The table: pass, median and p95 before and after, the change, and a mark where it is beyond
/// the spread (`slower`, `faster`) or a regression past `threshold_pct` (`REGRESSION`).
pub fn table(deltas: &[PassDelta], threshold_pct: f64) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:<28} {:>10} {:>8} {:>10} {:>8} {:>8}  verdict",
        "pass (GPU ms)", "median", "p95", "median", "p95", "change"
    );
    let _ = writeln!(out, "{:<28} {:>19} {:>19}", "", "before", "after");
    let ms = |s: Option<Stat>, f: fn(&Stat) -> f64| s.map_or("-".to_string(), |s| format!("{:.3}", f(&s)));
    for d in deltas {
        let change = d.change().map_or("-".to_string(), |c| format!("{:+.1}%", c * 100.0));
        let verdict = match (d.before, d.after) {
            (None, _) => "new",
            (_, None) => "gone",
            _ if d.regressed(threshold_pct) => "REGRESSION",
            _ if !d.beyond_spread() => "within spread",
            _ if d.change().unwrap_or(0.0) > 0.0 => "slower",
            _ => "faster",
        };
        let _ = writeln!(
            out,
            "{:<28} {:>10} {:>8} {:>10} {:>8} {:>8}  {verdict}",
            d.name,
            ms(d.before, |s| s.median_ms),
            ms(d.before, |s| s.p95_ms),
            ms(d.after, |s| s.median_ms),
            ms(d.after, |s| s.p95_ms),
            change
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn report(frame: [f64; 2], lighting: [f64; 2], tonemap: Option<[f64; 2]>) -> Value {
        let pass = |name: &str, [m, p]: [f64; 2], children: Vec<Value>| json!({"name": name, "median_ms": m, "p95_ms": p, "max_ms": p, "share": 0.5, "children": children});
        let post_children: Vec<Value> = tonemap.map(|t| pass("post/tonemap", t, vec![])).into_iter().collect();
        json!({
            "frame_median_ms": frame[0], "frame_p95_ms": frame[1], "frame_max_ms": frame[1],
            "passes": [pass("lighting", lighting, vec![]), pass("post", [1.0, 1.1], post_children)],
        })
    }

    #[test]
    fn a_slower_pass_beyond_the_spread_is_a_regression_and_one_inside_it_is_not() {
        let before = report([10.0, 10.5], [4.0, 4.1], Some([0.5, 0.6]));
        // Lighting 25% slower, well past its 0.1 + 0.1 ms spread; the frame 2% slower, inside
        // its 0.5 + 0.5 ms spread.
        let after = report([10.2, 10.7], [5.0, 5.1], Some([0.5, 0.6]));
        let d = diff(("a", &before), ("b", &after)).unwrap();
        let find = |n: &str| d.iter().find(|x| x.name == n).unwrap();
        assert!((find("lighting").change().unwrap() - 0.25).abs() < 1e-9);
        assert!(find("lighting").regressed(5.0) && !find("lighting").regressed(30.0));
        assert!(!find("frame").beyond_spread() && !find("frame").regressed(0.0));
        let table = table(&d, 5.0);
        assert!(table.lines().any(|l| l.starts_with("lighting") && l.ends_with("REGRESSION")), "{table}");
        assert!(table.lines().any(|l| l.starts_with("frame") && l.ends_with("within spread")), "{table}");
        assert!(table.contains("+25.0%"), "{table}");
    }

    #[test]
    fn a_faster_pass_is_no_regression_and_passes_on_one_side_are_named() {
        let before = report([10.0, 10.1], [4.0, 4.05], Some([0.5, 0.6]));
        let after = report([8.0, 8.1], [3.0, 3.05], None);
        let d = diff(("a", &before), ("b", &after)).unwrap();
        assert!(d.iter().all(|x| !x.regressed(0.0)));
        let table = table(&d, 5.0);
        assert!(table.lines().any(|l| l.starts_with("lighting") && l.ends_with("faster")), "{table}");
        assert!(table.lines().any(|l| l.starts_with("post/tonemap") && l.ends_with("gone")), "{table}");
    }

    #[test]
    fn a_report_of_another_shape_names_the_file_and_the_json_path() {
        let bad = json!({"frame_median_ms": 1.0, "frame_p95_ms": 1.0, "frame_max_ms": 1.0,
            "passes": [{"name": "shadow", "median_ms": "fast", "p95_ms": 1.0, "max_ms": 1.0}]});
        let err = diff(("old.json", &bad), ("new.json", &bad)).unwrap_err().to_string();
        assert_eq!(err, "old.json: $.passes[0].median_ms: no finite number (is it `piazza profile --json` output?)");
        let err = diff(("old.json", &json!({"passes": []})), ("new.json", &bad)).unwrap_err().to_string();
        assert!(err.starts_with("old.json: $.frame_median_ms: no finite number"), "{err}");
    }
}
