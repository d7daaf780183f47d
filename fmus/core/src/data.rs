//! Where the benchmark's data files are, and how to read its CSV matrices.
//!
//! Search order for the data directory:
//! 1. `MARTHS_BENCHMARK_DIR`, when set (the user's explicit choice);
//! 2. the FMU's `resources/` directory (a packaged FMU is self-contained);
//! 3. `../shared/benchmark` relative to the working directory, and beside the checkout
//!    (found from this crate's source location at build time).
//!
//! Two layouts are understood: this project's (`reference_structure/K_matrix.csv`, ...) and the
//! benchmark's official companion package as users download it
//! (`Support_files/FE_Model/REF_SAP2000_Model/K_matrix.csv`, ...). [`BenchmarkDir::file`] maps a
//! logical file name of the first layout onto whichever exists.

use std::path::{Path, PathBuf};

use nalgebra::DMatrix;

/// Environment variable naming the benchmark data directory.
pub const ENV_VAR: &str = "MARTHS_BENCHMARK_DIR";

/// A located benchmark data directory.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BenchmarkDir {
    pub root: PathBuf,
}

/// Alternative locations of each logical file in the official companion package.
const COMPANION: &[(&str, &[&str])] = &[
    (
        "reference_structure/K_matrix.csv",
        &["Support_files/FE_Model/REF_SAP2000_Model/K_matrix.csv"],
    ),
    (
        "reference_structure/M_matrix.csv",
        &["Support_files/FE_Model/REF_SAP2000_Model/M_matrix.csv"],
    ),
    (
        "ground_motions/ElCentroAccelNoScaling.mat",
        &["Support_files/Ground_motions/ElCentroAccelNoScaling.mat"],
    ),
    (
        "ground_motions/KobeAccelNoScaling.mat",
        &["Support_files/Ground_motions/KobeAccelNoScaling.mat"],
    ),
    (
        "ground_motions/MorganAccelNoScaling.mat",
        &["Support_files/Ground_motions/MorganAccelNoScaling.mat"],
    ),
];

impl BenchmarkDir {
    /// Locate the data directory (see the module doc for the order). `resources` is the FMU's
    /// resources directory, if any.
    pub fn locate(resources: Option<&Path>) -> Result<BenchmarkDir, String> {
        if let Some(dir) = std::env::var_os(ENV_VAR) {
            let root = PathBuf::from(dir);
            return if root.is_dir() {
                Ok(BenchmarkDir { root })
            } else {
                Err(format!(
                    "{ENV_VAR}={} is not a directory; point it at the benchmark data \
                     (the top folder of the benchmark's companion package, see the README's \
                     \"Benchmark data\") or unset it",
                    root.display()
                ))
            };
        }
        let mut tried = Vec::new();
        let mut candidates: Vec<PathBuf> = Vec::new();
        if let Some(r) = resources {
            candidates.push(r.to_path_buf());
        }
        candidates.push(PathBuf::from("../shared/benchmark"));
        // beside the checkout: <repo>/../shared/benchmark, from fmus/core at build time
        candidates.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/benchmark"));
        for c in candidates {
            if c.join("reference_structure").is_dir()
                || c.join("control_plant").is_dir()
                || c.join("ground_motions").is_dir()
                || c.join("Support_files").is_dir()
            {
                return Ok(BenchmarkDir { root: c });
            }
            tried.push(c.display().to_string());
        }
        Err(format!(
            "benchmark data not found (tried {}); set {ENV_VAR} to the benchmark data directory \
             (the companion package comes from mechs.designsafe-ci.org, Resources, \
             \"Project, Data & Benchmarks\")",
            tried.join(", ")
        ))
    }

    /// A data directory at a known path (tests).
    pub fn at(root: impl Into<PathBuf>) -> BenchmarkDir {
        BenchmarkDir { root: root.into() }
    }

    /// Path of a logical file (`reference_structure/K_matrix.csv`, ...) in whichever layout
    /// exists; an error names the file and every place looked.
    pub fn file(&self, logical: &str) -> Result<PathBuf, String> {
        let direct = self.root.join(logical);
        if direct.is_file() {
            return Ok(direct);
        }
        let mut tried = vec![direct.display().to_string()];
        for (name, alts) in COMPANION {
            if *name == logical {
                for a in *alts {
                    let p = self.root.join(a);
                    if p.is_file() {
                        return Ok(p);
                    }
                    tried.push(p.display().to_string());
                }
            }
        }
        Err(format!(
            "benchmark file {logical} not found (looked at {}); check {ENV_VAR}",
            tried.join(", ")
        ))
    }
}

/// Read a numeric CSV matrix (comma separated, no header; `#` lines are comments).
/// Errors name the file, the line and the problem.
pub fn read_matrix_csv(path: &Path) -> Result<DMatrix<f64>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read matrix file {}: {e}", path.display()))?;
    parse_matrix_csv(&text).map_err(|e| format!("matrix file {}: {e}", path.display()))
}

/// Parse CSV text into a matrix; every row must have the same number of finite numbers.
pub fn parse_matrix_csv(text: &str) -> Result<DMatrix<f64>, String> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let row = line
            .split(',')
            .map(|f| {
                let f = f.trim();
                match f.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(x),
                    _ => Err(format!("line {}: {f:?} is not a finite number", i + 1)),
                }
            })
            .collect::<Result<Vec<f64>, String>>()?;
        if let Some(first) = rows.first() {
            if first.len() != row.len() {
                return Err(format!(
                    "line {}: {} columns, expected {} like the first row",
                    i + 1,
                    row.len(),
                    first.len()
                ));
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err("no numbers in the file".into());
    }
    let (n, m) = (rows.len(), rows[0].len());
    Ok(DMatrix::from_fn(n, m, |i, j| rows[i][j]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let m = parse_matrix_csv("1,2\n3,4\n").unwrap();
        assert_eq!(m[(1, 0)], 3.0);
        assert!(parse_matrix_csv("1,2\n3\n").unwrap_err().contains("line 2"));
        assert!(parse_matrix_csv("1,x\n")
            .unwrap_err()
            .contains("not a finite number"));
        assert!(parse_matrix_csv("").is_err());
    }

    #[test]
    fn locates_shared_data() {
        let d = BenchmarkDir::locate(None).expect("../shared/benchmark beside the checkout");
        assert!(d.file("reference_structure/K_matrix.csv").is_ok());
        assert!(d.file("nope.csv").unwrap_err().contains("nope.csv"));
    }
}
