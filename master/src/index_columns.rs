//! The names of the index entries as columns (summary.csv, leaderboard.csv): `J<k>_<entry>`
//! in the entry order of indices.json (crate::table::ROWS, with `th` spelled `theta` as
//! crate::indices' doc names the rotations): J1_act1, J1_act2, .., J5_x27, J5_theta21, ..,
//! J8_x26, J8_theta22, J8_x13, J8_theta3, ..

use serde::Serialize;

/// One index entry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Column {
    /// `J<k>_<entry>`: J1_act1, J5_x27, J8_theta22, ...
    pub name: String,
    /// 0 for J1 .. 9 for J10.
    pub index: usize,
    /// Position in that index's list (crate::indices' entry order).
    pub entry: usize,
    pub unit: &'static str,
    /// A delay (J1, J4): ranked and worst by |value|.
    pub delay: bool,
}

/// Every index entry in the order of indices.json: the entries of crate::table::ROWS, with
/// `th` spelled `theta` as crate::indices' doc names the rotations.
pub fn columns() -> Vec<Column> {
    let mut c = Vec::new();
    for (index, (name, unit, entries)) in crate::table::ROWS.iter().enumerate() {
        for (entry, e) in entries.iter().enumerate() {
            let e = match e.strip_prefix("th") {
                Some(rest) => format!("theta{rest}"),
                None => e.to_string(),
            };
            c.push(Column {
                name: format!("{name}_{e}"),
                index,
                entry,
                unit,
                delay: matches!(*name, "J1" | "J4"),
            });
        }
    }
    c
}
