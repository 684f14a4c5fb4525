//! `--set KEY=VALUES` of `sweep` and `explore`: a key path into a scene or BRDF file and the
//! values it takes. KEY is a dotted TOML path, array entries by index
//! (`materials.teapot.brdfs.1.roughness`); VALUES is `A..B:N` (N values from A to B, ends
//! included), a list `a,b,c`, or one value. Values are TOML (numbers, `[r, g, b]`, strings).

#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    pub key: String,
    pub values: Vec<toml::Value>,
}

/// One value of a setting as a label reads it ("0.05", "[1, 0, 0]", "azimuth").
pub fn show(v: &toml::Value) -> String {
    show_among(v, std::slice::from_ref(v))
}

/// `v` as a label among the setting's `values`: a float with the fewest significant digits
/// (3 at least, 9 at most) that keep the values apart, so 0..1:4 reads 0, 0.333, 0.667, 1;
/// a value written with up to 6 digits (0.123456) keeps them.
pub fn show_among(v: &toml::Value, values: &[toml::Value]) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => {
            let apart = apart_digits(values);
            let exact = (1..=6).find(|&d| significant(*f, d).parse::<f64>() == Ok(*f)).unwrap_or(0);
            significant(*f, apart.max(exact))
        }
        other => other.to_string(),
    }
}

/// The fewest significant digits, 3..=9, at which the distinct floats of `values` stay distinct.
fn apart_digits(values: &[toml::Value]) -> usize {
    let mut floats: Vec<f64> = values.iter().filter_map(toml::Value::as_float).collect();
    floats.sort_by(f64::total_cmp);
    floats.dedup();
    (3..=9)
        .find(|&d| {
            let mut l: Vec<String> = floats.iter().map(|f| significant(*f, d)).collect();
            l.dedup();
            l.len() == floats.len()
        })
        .unwrap_or(9)
}

/// `f` rounded to `d` significant digits, in plain decimals, trailing zeros dropped.
fn significant(f: f64, d: usize) -> String {
    if f == 0.0 || !f.is_finite() {
        return format!("{f}");
    }
    let decimals = (d as i32 - 1 - f.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{f:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn value(s: &str) -> Result<toml::Value, String> {
    let s = s.trim();
    // A bare word is a string (phi=azimuth); anything else parses as a TOML value.
    match toml::from_str::<toml::Table>(&format!("v = {s}")) {
        Ok(mut t) => Ok(t.remove("v").expect("parsed above")),
        Err(_) if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') => {
            Ok(toml::Value::String(s.into()))
        }
        Err(_) => Err(format!("'{s}' is not a value (a number, [r, g, b], true/false or a word)")),
    }
}

/// A list split at its top-level commas: `[1, 0, 0],[0, 1, 0]` is two colours, `"a,b"` one string.
fn top_level_items(spec: &str) -> Vec<&str> {
    let (mut items, mut depth, mut quoted, mut start) = (Vec::new(), 0i32, false, 0);
    for (i, c) in spec.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '[' if !quoted => depth += 1,
            ']' if !quoted => depth -= 1,
            ',' if !quoted && depth == 0 => {
                items.push(&spec[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&spec[start..]);
    items
}

/// Parses `KEY=A..B:N`, `KEY=a,b,c` or `KEY=x`.
pub fn parse(arg: &str) -> Result<Setting, String> {
    let (key, spec) = arg.split_once('=').ok_or_else(|| format!("--set {arg}: expected KEY=VALUES (KEY=A..B:N, KEY=a,b,c or KEY=x)"))?;
    let key = key.trim();
    if key.is_empty() || key.split('.').any(str::is_empty) {
        return Err(format!("--set {arg}: '{key}' is not a key path (dotted, like materials.teapot.brdfs.1.roughness)"));
    }
    let values = if let Some((range, n)) = spec.split_once(':').filter(|(r, _)| r.contains("..")) {
        let (a, b) = range.split_once("..").expect("checked above");
        let num = |s: &str| s.trim().parse::<f64>().map_err(|_| format!("--set {arg}: '{s}' is not a number"));
        let (a, b) = (num(a)?, num(b)?);
        let n: usize = n.trim().parse().map_err(|_| format!("--set {arg}: the count '{n}' is not a whole number"))?;
        if !(2..=1000).contains(&n) {
            return Err(format!("--set {arg}: a range takes 2 to 1000 values, got {n}"));
        }
        (0..n).map(|k| toml::Value::Float(a + (b - a) * k as f64 / (n - 1) as f64)).collect()
    } else {
        top_level_items(spec).into_iter().map(|s| value(s).map_err(|e| format!("--set {arg}: {e}"))).collect::<Result<Vec<_>, _>>()?
    };
    Ok(Setting { key: key.to_string(), values })
}

/// Every combination of the settings' values (the first setting varies slowest).
pub fn grid(settings: &[Setting]) -> Vec<Vec<(String, toml::Value)>> {
    let mut out = vec![Vec::new()];
    for s in settings {
        out = out.into_iter().flat_map(|c| s.values.iter().map(move |v| [c.clone(), vec![(s.key.clone(), v.clone())]].concat())).collect();
    }
    out
}

/// Sets `key` in a parsed file. The path must exist up to its last segment, which may be new
/// in a table (a key left at its default); a number replaces a number of either kind.
pub fn apply(doc: &mut toml::Table, key: &str, v: &toml::Value) -> Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, path) = parts.split_last().expect("a key has a segment");
    let mut at: &mut toml::Value = doc.get_mut(parts[0]).ok_or_else(|| format!("{key}: the file has no '{}'", parts[0]))?;
    let mut walked = parts[0].to_string();
    if path.is_empty() {
        doc.insert(last.to_string(), v.clone());
        return Ok(());
    }
    for seg in &path[1..] {
        at = match at {
            toml::Value::Table(t) => t.get_mut(*seg),
            toml::Value::Array(a) => seg.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
            _ => None,
        }
        .ok_or_else(|| format!("{key}: '{walked}' has no '{seg}'"))?;
        walked = format!("{walked}.{seg}");
    }
    match at {
        toml::Value::Table(t) => {
            t.insert(last.to_string(), v.clone());
            Ok(())
        }
        toml::Value::Array(a) => {
            let i =
                last.parse::<usize>().ok().filter(|&i| i < a.len()).ok_or_else(|| format!("{key}: '{walked}' has no entry '{last}'"))?;
            a[i] = v.clone();
            Ok(())
        }
        _ => Err(format!("{key}: '{walked}' is a value, not a table")),
    }
}

/// An error in a file edited by `--set` values: its line and column point into the edited
/// text, not the user's file, so the values are named instead of a line.
pub fn blame(e: crate::Error, combo: &[(String, toml::Value)]) -> crate::Error {
    match e {
        crate::Error::Scene { file, message, .. } if !combo.is_empty() => {
            let set: Vec<String> = combo.iter().map(|(k, v)| format!("{k}={}", show(v))).collect();
            crate::Error::Setting { file, message: format!("with --set {}: {message}", set.join(" --set ")) }
        }
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_use_the_digits_that_tell_values_apart() {
        let labels = |arg: &str| {
            let s = parse(arg).unwrap();
            s.values.iter().map(|v| show_among(v, &s.values)).collect::<Vec<_>>()
        };
        assert_eq!(labels("r=0..1:4"), ["0", "0.333", "0.667", "1"]);
        assert_eq!(labels("r=0.05..0.75:8"), ["0.05", "0.15", "0.25", "0.35", "0.45", "0.55", "0.65", "0.75"]);
        assert_eq!(labels("r=1..1.001:3"), ["1", "1.0005", "1.001"]);
        assert_eq!(labels("r=0.123456,2e-7"), ["0.123456", "0.0000002"]);
        assert_eq!(labels("phi=polar,azimuth"), ["polar", "azimuth"]);
        assert_eq!(show(&toml::Value::Float(0.1 + 0.2)), "0.3");
    }

    #[test]
    fn ranges_lists_and_single_values() {
        let s = parse("materials.t.brdfs.1.roughness=0.1..0.8:8").unwrap();
        assert_eq!(s.values.len(), 8);
        assert_eq!(s.values[0].as_float(), Some(0.1));
        assert!((s.values[7].as_float().unwrap() - 0.8).abs() < 1e-15);
        let s = parse("phi=polar,azimuth").unwrap();
        assert_eq!(s.values, [toml::Value::String("polar".into()), toml::Value::String("azimuth".into())]);
        let s = parse("albedo=[1, 0, 0]").unwrap();
        assert_eq!(s.values.len(), 1);
        let s = parse("lights.0.color=[0.7,0.2,0.2],[0.2, 0.7, 0.2]").unwrap();
        assert_eq!(s.values.len(), 2);
        assert_eq!(s.values[1].as_array().map(|a| a.len()), Some(3));
        assert_eq!(parse("name=\"a,b\"").unwrap().values, [toml::Value::String("a,b".into())]);
        assert!(parse("roughness").is_err());
        assert!(parse("a..b=1").is_err());
        assert!(parse("m=0..1:1").is_err());
        assert!(parse("m=0..x:4").is_err());
    }

    #[test]
    fn apply_follows_tables_and_arrays() {
        let mut doc: toml::Table =
            toml::from_str("[materials.t]\nbrdfs = [{ model = \"lambert\" }, { model = \"cook-torrance\", roughness = 0.3 }]").unwrap();
        apply(&mut doc, "materials.t.brdfs.1.roughness", &toml::Value::Float(0.5)).unwrap();
        assert_eq!(doc["materials"]["t"]["brdfs"][1]["roughness"].as_float(), Some(0.5));
        // A key left at its default is added.
        apply(&mut doc, "materials.t.brdfs.1.r0", &toml::Value::Float(0.9)).unwrap();
        assert_eq!(doc["materials"]["t"]["brdfs"][1]["r0"].as_float(), Some(0.9));
        assert!(apply(&mut doc, "materials.u.x", &toml::Value::Float(1.0)).unwrap_err().contains("has no 'u'"));
        assert!(apply(&mut doc, "materials.t.brdfs.7.m", &toml::Value::Float(1.0)).is_err());
    }

    #[test]
    fn a_grid_is_every_combination() {
        let a = parse("a=1,2").unwrap();
        let b = parse("b=x,y,z").unwrap();
        let g = grid(&[a, b]);
        assert_eq!(g.len(), 6);
        assert_eq!(show(&g[1][1].1), "y");
        assert_eq!(show(&g[3][0].1), "2");
    }
}
