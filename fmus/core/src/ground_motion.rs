//! Ground motion records (docs/MODEL.md "Ground motions"): unscaled acceleration samples
//! `(t_i, a_i)` [s, m/s^2], evaluated by linear interpolation between samples and zero outside
//! the record, `a_g(t) = a_i + (a_{i+1} - a_i) (t - t_i) / (t_{i+1} - t_i)`; resampling to
//! 1024 Hz is this at `t = k / 1024`.
//!
//! Formats, chosen by the file extension:
//! - `.csv` / `.txt`: `time_s,accel_m_per_s2` rows, `#` comments, an optional header row;
//! - `.mat`: MATLAB v5, one 2 x N (or N x 2) array `[t; a]` (the benchmark's originals);
//! - `.at2`: PEER NGA (`NPTS=..., DT=...` on line 4, values in g, t starting at 0).
//!
//! Names `elcentro`, `kobe`, `morgan` map to the benchmark's records: the companion package's
//! `.mat` originals, a `.csv` beside them only where no `.mat` is found. A named record so
//! reads the same samples from the benchmark directory as from an FMU's resources/ (which hold
//! the `.mat`): the CSV's decimal text rounds some samples in the last bits.

use std::path::Path;

use crate::data::BenchmarkDir;

use crate::mat5;

/// Standard gravity [m/s^2] (PEER records are in g).
pub const G: f64 = 9.80665;

/// The benchmark's records: name, file stem under `ground_motions/`.
pub const RECORDS: [(&str, &str); 3] = [
    ("elcentro", "ElCentroAccelNoScaling"),
    ("kobe", "KobeAccelNoScaling"),
    ("morgan", "MorganAccelNoScaling"),
];

/// An unscaled acceleration record.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundMotion {
    /// Where it came from (file path), for messages.
    pub source: String,
    time: Vec<f64>,
    accel: Vec<f64>,
}

impl GroundMotion {
    /// A record from samples: at least two, finite, strictly increasing times.
    pub fn new(source: &str, time: Vec<f64>, accel: Vec<f64>) -> Result<GroundMotion, String> {
        if time.len() != accel.len() {
            return Err(format!(
                "{source}: {} times but {} accelerations",
                time.len(),
                accel.len()
            ));
        }
        if time.len() < 2 {
            return Err(format!(
                "{source}: a record needs at least two samples, found {}",
                time.len()
            ));
        }
        for (i, (&t, &a)) in time.iter().zip(&accel).enumerate() {
            if !t.is_finite() || !a.is_finite() {
                return Err(format!(
                    "{source}: sample {} is not finite (t = {t}, a = {a})",
                    i + 1
                ));
            }
            if i > 0 && t <= time[i - 1] {
                return Err(format!(
                    "{source}: time {t} s of sample {} does not increase (previous {} s); the \
                     first column must be the time in s",
                    i + 1,
                    time[i - 1]
                ));
            }
        }
        Ok(GroundMotion {
            source: source.to_string(),
            time,
            accel,
        })
    }

    /// A benchmark record by name (`elcentro`, `kobe`, `morgan`) or a file path.
    pub fn load(record: &str, dir: Option<&BenchmarkDir>) -> Result<GroundMotion, String> {
        let key = record.trim();
        if let Some((_, stem)) = RECORDS.iter().find(|(n, _)| n.eq_ignore_ascii_case(key)) {
            let dir = match dir {
                Some(d) => d.clone(),
                None => BenchmarkDir::locate(None)?,
            };
            let mat = format!("ground_motions/{stem}.mat");
            let path = dir
                .file(&mat)
                .or_else(|_| dir.file(&format!("ground_motions/{stem}.csv")))?;
            return GroundMotion::from_file(&path);
        }
        let path = Path::new(key);
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if !path.is_file() {
            return Err(if ext.is_some() || key.contains('/') {
                format!("ground motion file {key} does not exist; check the record parameter")
            } else {
                format!(
                    "unknown record {key:?}: use elcentro, kobe, morgan or the path of a .csv, \
                     .mat or .AT2 file"
                )
            });
        }
        GroundMotion::from_file(path)
    }

    /// Read a record file, format by extension.
    pub fn from_file(path: &Path) -> Result<GroundMotion, String> {
        let src = path.display().to_string();
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        let read_text = || {
            std::fs::read_to_string(path)
                .map_err(|e| format!("cannot read ground motion file {src}: {e}"))
        };
        let (t, a) = match ext.as_deref() {
            Some("csv") | Some("txt") => parse_csv(&read_text()?),
            Some("at2") => parse_at2(&read_text()?),
            Some("mat") => {
                let bytes = std::fs::read(path)
                    .map_err(|e| format!("cannot read ground motion file {src}: {e}"))?;
                parse_mat(&bytes)
            }
            _ => Err(
                "unknown ground motion format: use .csv (time_s,accel_m_per_s2), .mat \
                      (MATLAB v5 2 x N [t; a]) or .AT2 (PEER NGA)"
                    .to_string(),
            ),
        }
        .map_err(|e| format!("ground motion file {src}: {e}"))?;
        GroundMotion::new(&src, t, a)
    }

    /// Acceleration [m/s^2] at `t` (linear interpolation, zero outside the record).
    pub fn at(&self, t: f64) -> f64 {
        self.at_from(t, &mut 0)
    }

    /// [`GroundMotion::at`] with a cursor: `hint` is the sample interval of the last call
    /// (updated); stepping forward in time finds the next interval in O(1), anything else by
    /// binary search. Same value as `at` for any hint.
    pub fn at_from(&self, t: f64, hint: &mut usize) -> f64 {
        let n = self.time.len();
        if !(t >= self.time[0] && t <= self.time[n - 1]) {
            return 0.0;
        }
        // the last sample at or before t
        let fits = |i: usize| self.time[i] <= t && (i + 1 == n || t < self.time[i + 1]);
        let i = if *hint < n && fits(*hint) {
            *hint
        } else if *hint + 1 < n && fits(*hint + 1) {
            *hint + 1
        } else {
            self.time.partition_point(|&x| x <= t) - 1
        };
        *hint = i;
        if i + 1 == n {
            return self.accel[i];
        }
        let (t0, t1) = (self.time[i], self.time[i + 1]);
        self.accel[i] + (self.accel[i + 1] - self.accel[i]) * (t - t0) / (t1 - t0)
    }

    /// Samples at `k / fs`, `k = 0 ..= ceil(t_end fs)`.
    pub fn resample(&self, fs: f64) -> Vec<f64> {
        let n = (self.end_time() * fs).ceil() as usize;
        (0..=n).map(|k| self.at(k as f64 / fs)).collect()
    }

    /// Time of the last sample [s].
    pub fn end_time(&self) -> f64 {
        self.time[self.time.len() - 1]
    }

    /// Largest |a| [m/s^2].
    pub fn peak(&self) -> f64 {
        self.accel.iter().fold(0.0, |m, a| m.max(a.abs()))
    }

    /// The time [s] of the first sample whose |a| reaches `fraction` of the peak (where the
    /// record's motion starts), on the record's own sample times; None for an all-zero record.
    pub fn first_reaching(&self, fraction: f64) -> Option<f64> {
        let peak = self.peak();
        (peak > 0.0)
            .then(|| {
                self.time
                    .iter()
                    .zip(&self.accel)
                    .find(|(_, a)| a.abs() >= fraction * peak)
                    .map(|(t, _)| *t)
            })
            .flatten()
    }

    /// Number of samples of the original record.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Always false (a record has at least two samples).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

type Samples = (Vec<f64>, Vec<f64>);

/// `time_s,accel_m_per_s2` rows; `#` comments; one non-numeric header row allowed first.
pub fn parse_csv(text: &str) -> Result<Samples, String> {
    let (mut t, mut a) = (Vec::new(), Vec::new());
    let mut header = false;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: Result<Vec<f64>, _> = f.iter().map(|s| s.parse::<f64>()).collect();
        match nums {
            Ok(v) if v.len() == 2 => {
                t.push(v[0]);
                a.push(v[1]);
            }
            Ok(v) => {
                return Err(format!(
                    "line {}: {} columns, expected time_s,accel_m_per_s2",
                    i + 1,
                    v.len()
                ))
            }
            Err(_) if t.is_empty() && !header && f.iter().all(|s| s.parse::<f64>().is_err()) => {
                header = true; // a header row such as time_s,accel_m_per_s2
            }
            Err(_) => {
                return Err(format!(
                    "line {}: {line:?} is not two numbers time_s,accel_m_per_s2",
                    i + 1
                ))
            }
        }
    }
    Ok((t, a))
}

/// The 2 x N (or N x 2) array `[t; a]` of a MAT v5 file.
pub fn parse_mat(bytes: &[u8]) -> Result<Samples, String> {
    let arrays = mat5::read_arrays(bytes)?;
    for arr in &arrays {
        match arr.dims.as_slice() {
            [2, n] if *n >= 2 => {
                let t = arr.data.iter().step_by(2).copied().collect();
                let a = arr.data.iter().skip(1).step_by(2).copied().collect();
                return Ok((t, a));
            }
            [n, 2] if *n > 2 => return Ok((arr.data[..*n].to_vec(), arr.data[*n..].to_vec())),
            _ => {}
        }
    }
    let found: Vec<String> = arrays
        .iter()
        .map(|a| format!("{} {:?}", a.name, a.dims))
        .collect();
    Err(format!(
        "no 2 x N numeric array [t; a] in the file (found: {})",
        if found.is_empty() {
            "no numeric arrays".to_string()
        } else {
            found.join(", ")
        }
    ))
}

/// PEER NGA `.AT2`: 3 header lines, then `NPTS=n, DT=dt SEC` (or the older `n dt NPTS, DT`),
/// then n values in g.
pub fn parse_at2(text: &str) -> Result<Samples, String> {
    let lines: Vec<&str> = text.lines().collect();
    if lines.len() < 5 {
        return Err("too short for a PEER .AT2 record (4 header lines, then values)".into());
    }
    if !lines[2].to_ascii_uppercase().contains("UNITS OF G") {
        return Err(format!(
            "line 3 {:?} does not say UNITS OF G; only acceleration records in g are supported",
            lines[2].trim()
        ));
    }
    let (npts, dt) = parse_at2_counts(lines[3])
        .ok_or_else(|| format!("line 4 {:?} does not give NPTS and DT", lines[3].trim()))?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!("line 4: DT = {dt} is not a positive time step"));
    }
    let mut a = Vec::with_capacity(npts);
    for (i, line) in lines.iter().enumerate().skip(4) {
        for f in line.split_whitespace() {
            let x: f64 = f
                .parse()
                .map_err(|_| format!("line {}: {f:?} is not a number", i + 1))?;
            a.push(x * G);
        }
    }
    if a.len() < npts {
        return Err(format!(
            "NPTS = {npts} but only {} values follow (truncated file?)",
            a.len()
        ));
    }
    a.truncate(npts);
    let t = (0..npts).map(|k| k as f64 * dt).collect();
    Ok((t, a))
}

fn parse_at2_counts(line: &str) -> Option<(usize, f64)> {
    let up = line.to_ascii_uppercase();
    let clean = up.replace(['=', ','], " ");
    let words: Vec<&str> = clean.split_whitespace().collect();
    if let (Some(i), Some(j)) = (
        words.iter().position(|w| *w == "NPTS"),
        words.iter().position(|w| *w == "DT"),
    ) {
        // new format: NPTS= n, DT= dt SEC
        if let (Some(n), Some(dt)) = (words.get(i + 1), words.get(j + 1)) {
            if let (Ok(n), Ok(dt)) = (n.parse::<usize>(), dt.parse::<f64>()) {
                return Some((n, dt));
            }
        }
        // old format: n dt NPTS, DT
        if let (Ok(n), Ok(dt)) = (
            words.first()?.parse::<usize>(),
            words.get(1)?.parse::<f64>(),
        ) {
            return Some((n, dt));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_motion_starts_at_the_first_sample_reaching_the_fraction_on_uneven_times() {
        // uneven spacing: the fourth sample (t = 0.75 s) is the first at 5 % of the 2.0 peak
        let g = GroundMotion::new(
            "uneven",
            vec![0.0, 0.5, 0.6, 0.75, 2.0, 2.1],
            vec![0.0, 0.01, -0.05, 0.1, -2.0, 0.0],
        )
        .unwrap();
        assert_eq!(g.first_reaching(0.05), Some(0.75));
        let still = GroundMotion::new("still", vec![0.0, 1.0], vec![0.0, 0.0]).unwrap();
        assert_eq!(still.first_reaching(0.05), None);
    }

    fn dir() -> BenchmarkDir {
        BenchmarkDir::locate(None).unwrap()
    }

    #[test]
    fn benchmark_records_match_the_spec() {
        // the benchmark's problem statement: El Centro dt 0.02 s, 2060 samples, PGA 3.135; Kobe dt 0.01, 6.33;
        // Morgan Hill dt 0.005, 2.39
        for (name, dt, n, pga) in [
            ("elcentro", 0.02, Some(2060), 3.135),
            ("kobe", 0.01, None, 6.33),
            ("morgan", 0.005, None, 2.39),
        ] {
            let g = GroundMotion::load(name, Some(&dir())).unwrap();
            assert!(((g.time[1] - g.time[0]) - dt).abs() < 1e-9, "{name}");
            if let Some(n) = n {
                assert_eq!(g.len(), n);
            }
            assert!((g.peak() - pga).abs() < 0.005, "{name} PGA {}", g.peak());
        }
    }

    #[test]
    fn a_named_record_reads_the_mat_original_wherever_it_is_found() {
        // the benchmark directory holds both forms, an FMU's resources/ only the .mat: a run must
        // not change in the last bits with MARTHS_BENCHMARK_DIR set or unset
        let d = dir();
        for (name, stem) in RECORDS {
            let named = GroundMotion::load(name, Some(&d)).unwrap();
            let mat =
                GroundMotion::from_file(&d.file(&format!("ground_motions/{stem}.mat")).unwrap())
                    .unwrap();
            let differ = (named.time.iter().zip(&mat.time))
                .chain(named.accel.iter().zip(&mat.accel))
                .filter(|(a, b)| a.to_bits() != b.to_bits())
                .count();
            assert!(
                named.len() == mat.len() && differ == 0,
                "{name}: {differ} of the {} times and accelerations differ from the .mat's",
                2 * mat.len()
            );
        }
    }

    #[test]
    fn csv_and_mat_originals_agree() {
        let d = dir();
        for (_, stem) in RECORDS {
            let c =
                GroundMotion::from_file(&d.file(&format!("ground_motions/{stem}.csv")).unwrap())
                    .unwrap();
            let m =
                GroundMotion::from_file(&d.file(&format!("ground_motions/{stem}.mat")).unwrap())
                    .unwrap();
            assert_eq!(c.len(), m.len());
            for i in 0..c.len() {
                assert!(
                    (c.time[i] - m.time[i]).abs() < 1e-9 && (c.accel[i] - m.accel[i]).abs() < 1e-9
                );
            }
        }
    }

    #[test]
    fn interpolates_and_pads_with_zeros() {
        let g = GroundMotion::new("t", vec![0.0, 0.02, 0.04], vec![0.0, 1.0, -1.0]).unwrap();
        assert_eq!(g.at(0.01), 0.5);
        assert!((g.at(0.03)).abs() < 1e-15);
        assert_eq!(g.at(0.04), -1.0);
        assert_eq!(g.at(0.0400001), 0.0);
        assert_eq!(g.at(-1.0), 0.0);
        let mut hint = 0;
        for k in [0usize, 3, 4, 5, 1, 2, 7, 8, 0, 6] {
            let t = k as f64 * 0.005;
            assert_eq!(g.at_from(t, &mut hint), g.at(t), "t = {t}");
        }
        let r = g.resample(100.0);
        assert_eq!(r.len(), 5);
        assert!((r[1] - 0.5).abs() < 1e-12 && (r[3]).abs() < 1e-12);
    }

    #[test]
    fn reads_peer_at2_both_header_styles() {
        let new = "PEER NGA STRONG MOTION DATABASE RECORD\nIMPERIAL VALLEY 5/19/40\n\
                   ACCELERATION TIME HISTORY IN UNITS OF G\nNPTS=    5, DT=   .0100 SEC\n\
                   0.1E+00  0.2E+00 -0.1E+00\n0.0 0.5\n";
        let (t, a) = parse_at2(new).unwrap();
        assert_eq!(t.len(), 5);
        assert!((t[4] - 0.04).abs() < 1e-15 && (a[4] - 0.5 * G).abs() < 1e-12);
        let old =
            "PEER STRONG MOTION DATABASE RECORD\nX\nACCELERATION TIME HISTORY IN UNITS OF G\n\
                   3    0.005    NPTS, DT\n1 2 3\n";
        let (t, a) = parse_at2(old).unwrap();
        assert_eq!((t[2], a[2]), (0.01, 3.0 * G));
        let short = new.replace("NPTS=    5", "NPTS=    7");
        assert!(parse_at2(&short).unwrap_err().contains("truncated"));
        let cms = new.replace("UNITS OF G", "CM/SEC/SEC");
        assert!(parse_at2(&cms).unwrap_err().contains("UNITS OF G"));
    }

    #[test]
    fn reads_csv_with_header_and_rejects_junk() {
        let (t, a) = parse_csv("time_s,accel_m_per_s2\n# c\n0,1\n0.5,2\n").unwrap();
        assert_eq!((t, a), (vec![0.0, 0.5], vec![1.0, 2.0]));
        assert!(parse_csv("0,1\n0.5,x\n").unwrap_err().contains("line 2"));
        assert!(parse_csv("0,1,2\n").unwrap_err().contains("columns"));
        let e = GroundMotion::new("f.csv", vec![0.0, 0.0], vec![1.0, 1.0]).unwrap_err();
        assert!(
            e.contains("f.csv") && e.contains("does not increase"),
            "{e}"
        );
    }

    #[test]
    fn errors_name_the_record_or_file() {
        let e = GroundMotion::load("northridge", Some(&dir())).unwrap_err();
        assert!(
            e.contains("unknown record") && e.contains("elcentro"),
            "{e}"
        );
        let e = GroundMotion::load("/nonexistent/x.csv", Some(&dir())).unwrap_err();
        assert!(
            e.contains("/nonexistent/x.csv") && e.contains("does not exist"),
            "{e}"
        );
        let tmp = std::env::temp_dir().join(format!("marths-gm-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        let bad = tmp.join("bad.csv");
        std::fs::write(&bad, "0,0\n0.1,nan\n").unwrap();
        let e = GroundMotion::load(bad.to_str().unwrap(), None).unwrap_err();
        assert!(e.contains("bad.csv"), "{e}");
        let mat = tmp.join("bad.mat");
        std::fs::write(&mat, b"MATLAB 5.0 but too short").unwrap();
        let e = GroundMotion::load(mat.to_str().unwrap(), None).unwrap_err();
        assert!(e.contains("bad.mat") && e.contains("too short"), "{e}");
        let ok = tmp.join("ok.mat");
        std::fs::write(
            &ok,
            crate::mat5::tests::mat_file("A", 2, 2, &[0.0, 1.0, 0.5, 2.0], true),
        )
        .unwrap();
        assert_eq!(
            GroundMotion::load(ok.to_str().unwrap(), None)
                .unwrap()
                .at(0.25),
            1.5
        );
        let wrong = tmp.join("wrong.mat");
        std::fs::write(
            &wrong,
            crate::mat5::tests::mat_file("A", 3, 3, &[0.0; 9], false),
        )
        .unwrap();
        let e = GroundMotion::load(wrong.to_str().unwrap(), None).unwrap_err();
        assert!(e.contains("no 2 x N") && e.contains("A [3, 3]"), "{e}");
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
