//! Shared by the SIL tests: reading the logs by column name.

use std::path::Path;

/// `(t, value)` of the column `name` of a CSV log (rows too short for it are skipped).
pub fn column(path: &Path, name: &str) -> Vec<(f64, String)> {
    let mut r = csv::ReaderBuilder::new()
        .flexible(true)
        .from_path(path)
        .unwrap();
    let k = r
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("{}: no column {name}", path.display()));
    r.records()
        .map(|rec| rec.unwrap())
        .filter(|rec| rec.len() > k)
        .map(|rec| (rec[0].parse().unwrap_or(f64::NAN), rec[k].to_string()))
        .collect()
}

/// [`column`] parsed as numbers (NaN where a field is empty).
#[allow(dead_code)] // not every test file uses it
pub fn numbers(path: &Path, name: &str) -> Vec<(f64, f64)> {
    column(path, name)
        .into_iter()
        .map(|(t, v)| (t, v.parse().unwrap_or(f64::NAN)))
        .collect()
}
