//! The board file of `marths leaderboard` (format in the module doc of crate::leaderboard):
//! read, checked key by key (an error names the key and the remedy), paths resolved against
//! the board file's folder, and each (entry, record) pair turned into the arguments of its
//! `marths run`.

use std::path::{Path, PathBuf};

use serde::Serialize;

/// The top-level keys a board file may have.
const KEYS: [&str; 9] = [
    "out",
    "workers",
    "records",
    "scale",
    "trials",
    "duration",
    "timeout",
    "step_timeout",
    "entry",
];

/// The keys an `[[entry]]` may have.
const ENTRY_KEYS: [&str; 4] = ["name", "controller", "map", "set"];

/// Wall seconds a child run may take when the board gives no `timeout`.
pub const DEFAULT_TIMEOUT_S: f64 = 3600.0;

/// One ground motion of the board.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    /// The name of its result folder OUT/ENTRY/NAME: a benchmark record's name, or the file
    /// stem of a record file.
    pub name: String,
    /// What `--record` gets: the benchmark name, or the record file's absolute path.
    pub arg: String,
}

/// One controller under test.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Entry {
    pub name: String,
    /// The controller FMU (absolute), None for a built-in controller.
    pub controller: Option<PathBuf>,
    /// Each a `--map` (INTERFACE=VARIABLE as given, or a map file made absolute).
    pub map: Vec<String>,
    /// Each a `--set` (as given).
    pub set: Vec<String>,
}

impl Entry {
    /// "built-in", or the controller FMU's path.
    pub fn source(&self) -> String {
        match &self.controller {
            Some(p) => p.display().to_string(),
            None => "built-in".into(),
        }
    }
}

/// A checked board.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Board {
    /// The board file.
    pub file: PathBuf,
    /// The result root.
    pub out: PathBuf,
    pub workers: usize,
    pub records: Vec<Record>,
    pub scale: Option<f64>,
    pub trials: Option<u32>,
    pub duration: Option<f64>,
    /// Wall seconds per child run.
    pub timeout: f64,
    /// `--step-timeout` of each run [s].
    pub step_timeout: Option<f64>,
    pub entries: Vec<Entry>,
}

/// Reads the keys of one table, naming the table in every error.
struct Keys<'a> {
    table: &'a toml::Table,
    /// "board file F" or "board file F: entry 2 (\"name\")".
    at: String,
}

impl Keys<'_> {
    fn err(&self, key: &str, why: &str) -> String {
        format!("{}: key {key:?} {why}", self.at)
    }

    fn refuse_unknown(&self, known: &[&str]) -> Result<(), String> {
        match self.table.keys().find(|k| !known.contains(&k.as_str())) {
            Some(k) => Err(self.err(
                k,
                &format!(
                    "is not a board key; remove it or fix its spelling (keys: {})",
                    known.join(", ")
                ),
            )),
            None => Ok(()),
        }
    }

    fn string(&self, key: &str, example: &str) -> Result<Option<String>, String> {
        match self.table.get(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) if !s.trim().is_empty() => Ok(Some(s.clone())),
            Some(_) => Err(self.err(key, &format!("must be a non-empty string: {example}"))),
        }
    }

    fn strings(&self, key: &str, example: &str) -> Result<Vec<String>, String> {
        let bad = || self.err(key, &format!("must be a list of strings: {example}"));
        match self.table.get(key) {
            None => Ok(Vec::new()),
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|v| v.as_str().map(str::to_string).ok_or_else(bad))
                .collect(),
            Some(_) => Err(bad()),
        }
    }

    /// A positive number (an integer is taken as one).
    fn positive(&self, key: &str, example: &str) -> Result<Option<f64>, String> {
        let x = match self.table.get(key) {
            None => return Ok(None),
            Some(toml::Value::Float(f)) => *f,
            Some(toml::Value::Integer(i)) => *i as f64,
            Some(_) => f64::NAN,
        };
        if x.is_finite() && x > 0.0 {
            Ok(Some(x))
        } else {
            Err(self.err(key, &format!("must be a positive number: {example}")))
        }
    }

    /// An integer of at least 1.
    fn count(&self, key: &str, why: &str) -> Result<Option<u32>, String> {
        match self.table.get(key) {
            None => Ok(None),
            Some(toml::Value::Integer(n)) if *n >= 1 && *n <= u32::MAX as i64 => {
                Ok(Some(*n as u32))
            }
            Some(_) => Err(self.err(key, why)),
        }
    }
}

/// `path` against the board's folder, absolute.
fn beside(dir: &Path, path: &str) -> PathBuf {
    let p = dir.join(path);
    std::path::absolute(&p).unwrap_or(p)
}

/// Whether `name` can name a result folder: letters, digits, `-`, `_`, `.`, not starting
/// with `.`.
fn folder_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
}

/// The board's records: benchmark names as they are, anything else a file beside the board.
fn records(keys: &Keys, dir: &Path) -> Result<Vec<Record>, String> {
    let example = "records = [\"elcentro\", \"kobe\"] (benchmark names or record files)";
    let list = keys.strings("records", example)?;
    if list.is_empty() {
        return Err(keys.err(
            "records",
            &format!("is missing or empty: list at least one ground motion, {example}"),
        ));
    }
    let mut out: Vec<Record> = Vec::new();
    for r in list {
        let known = marths_core::ground_motion::RECORDS
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(r.trim()));
        let record =
            match known {
                Some((n, _)) => Record {
                    name: n.to_string(),
                    arg: n.to_string(),
                },
                None => {
                    let path = beside(dir, r.trim());
                    if !path.is_file() {
                        return Err(keys.err(
                            "records",
                            &format!(
                            "names {r:?}, which is neither a benchmark record ({}) nor a file: \
                             {} does not exist (record files are relative to the board file)",
                            marths_core::ground_motion::RECORDS.map(|(n, _)| n).join(", "),
                            path.display()
                        ),
                        ));
                    }
                    let stem = path
                        .file_stem()
                        .map(|s| s.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    Record {
                        name: stem,
                        arg: path.display().to_string(),
                    }
                }
            };
        if !folder_name(&record.name) {
            return Err(keys.err(
                "records",
                &format!(
                    "names the file {r:?}, whose stem {:?} cannot name a result folder; \
                     rename the file (letters, digits, -, _, .)",
                    record.name
                ),
            ));
        }
        if out.iter().any(|o| o.name == record.name) {
            return Err(keys.err(
                "records",
                &format!(
                    "lists {:?} twice (results go to OUT/ENTRY/{}); list each record once",
                    record.name, record.name
                ),
            ));
        }
        out.push(record);
    }
    Ok(out)
}

/// One `[[entry]]`.
fn entry(t: &toml::Table, i: usize, file: &str, dir: &Path) -> Result<Entry, String> {
    let mut keys = Keys {
        table: t,
        at: format!("board file {file}: entry {}", i + 1),
    };
    let name = keys
        .string("name", "name = \"my-pi\"")?
        .ok_or_else(|| keys.err("name", "is missing: give every [[entry]] a name = \"...\""))?;
    keys.at += &format!(" ({name:?})");
    if !folder_name(&name) {
        return Err(keys.err(
            "name",
            "names a result folder: use letters, digits, -, _ and . (not first)",
        ));
    }
    keys.refuse_unknown(&ENTRY_KEYS)?;
    let controller = match keys.string("controller", "controller = \"my_pi.fmu\"")? {
        None => None,
        Some(c) => {
            let path = beside(dir, &c);
            if !path.is_file() {
                return Err(keys.err(
                    "controller",
                    &format!(
                        "names {}, which does not exist; give the controller FMU's path \
                         relative to the board file",
                        path.display()
                    ),
                ));
            }
            Some(path)
        }
    };
    let set = keys.strings("set", "set = [\"controller.kp1=2.0\"]")?;
    if let Some(s) = set.iter().find(|s| !s.contains('=')) {
        return Err(keys.err(
            "set",
            &format!("has {s:?}: each must be INSTANCE.VARIABLE=VALUE"),
        ));
    }
    let map: Vec<String> = keys
        .strings("map", "map = [\"controller.u1=u[1]\"] or [\"map.toml\"]")?
        .into_iter()
        .map(|m| {
            if m.contains('=') {
                return Ok(m);
            }
            let path = beside(dir, &m);
            if path.is_file() {
                Ok(path.display().to_string())
            } else {
                Err(keys.err(
                    "map",
                    &format!(
                        "has {m:?}, neither INSTANCE.INTERFACE=VARIABLE nor a map file: {} \
                         does not exist (map files are relative to the board file)",
                        path.display()
                    ),
                ))
            }
        })
        .collect::<Result<_, _>>()?;
    if !map.is_empty() && controller.is_none() {
        return Err(keys.err(
            "map",
            "maps the variables of a controller FMU: give the entry a controller = \"FMU\" too, \
             or remove map",
        ));
    }
    Ok(Entry {
        name,
        controller,
        map,
        set,
    })
}

impl Board {
    /// Read and check the board file at `path`.
    pub fn load(path: &Path) -> Result<Board, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read board file {}: {e}", path.display()))?;
        Board::parse(&text, path)
    }

    /// Check the text of the board file `path` (which resolves its relative paths).
    pub fn parse(text: &str, path: &Path) -> Result<Board, String> {
        let file = path.display().to_string();
        let doc: toml::Table = text
            .parse()
            .map_err(|e| format!("board file {file} is not valid TOML: {e}"))?;
        let keys = Keys {
            table: &doc,
            at: format!("board file {file}"),
        };
        keys.refuse_unknown(&KEYS)?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "leaderboard".into());
        let out = beside(
            dir,
            &keys
                .string("out", "out = \"leaderboard_out\"")?
                .unwrap_or(format!("{stem}_out")),
        );
        let workers =
            match keys.count("workers", "must be an integer of at least 1: workers = 2")? {
                Some(n) => n as usize,
                None => std::thread::available_parallelism().map_or(1, |n| n.get()),
            };
        let trials = keys.count(
            "trials",
            "must be an integer of at least 1 (trial 0 is the nominal plant, 1.. uncertain \
             ones): trials = 4",
        )?;
        let entries = match doc.get("entry") {
            Some(toml::Value::Array(list)) => list
                .iter()
                .enumerate()
                .map(|(i, e)| match e {
                    toml::Value::Table(t) => entry(t, i, &file, dir),
                    _ => Err(keys.err("entry", "must be a list of tables: write [[entry]]")),
                })
                .collect::<Result<Vec<_>, _>>()?,
            Some(_) => return Err(keys.err("entry", "must be a list of tables: write [[entry]]")),
            None => Vec::new(),
        };
        if entries.is_empty() {
            return Err(keys.err(
                "entry",
                "is missing: add at least one controller, [[entry]] name = \"seed-pi\" set = \
                 [\"controller.mode=seed-pi\"]",
            ));
        }
        for (i, e) in entries.iter().enumerate() {
            if let Some(j) = entries[..i].iter().position(|x| x.name == e.name) {
                return Err(keys.err(
                    "entry",
                    &format!(
                        "has the name {:?} twice (entries {} and {}); give each entry its own name",
                        e.name,
                        j + 1,
                        i + 1
                    ),
                ));
            }
        }
        Ok(Board {
            file: path.to_path_buf(),
            out,
            workers,
            records: records(&keys, dir)?,
            scale: keys.positive("scale", "scale = 0.8")?,
            trials,
            duration: keys.positive("duration", "duration = 20.0")?,
            timeout: keys
                .positive("timeout", "timeout = 900 (wall seconds per run)")?
                .unwrap_or(DEFAULT_TIMEOUT_S),
            step_timeout: keys.positive("step_timeout", "step_timeout = 10")?,
            entries,
        })
    }

    /// The result folder of entry `e` on record `r`: OUT/ENTRY/RECORD.
    pub fn run_dir(&self, e: usize, r: usize) -> PathBuf {
        self.out
            .join(&self.entries[e].name)
            .join(&self.records[r].name)
    }

    /// The arguments of the `marths run` of entry `e` on record `r`.
    pub fn run_args(&self, e: usize, r: usize) -> Vec<String> {
        let entry = &self.entries[e];
        let mut a: Vec<String> = ["run", "--quiet", "--no-plots", "--record"]
            .map(String::from)
            .into();
        a.push(self.records[r].arg.clone());
        if let Some(n) = self.trials {
            a.extend(["--trials".into(), n.to_string()]);
        }
        a.extend(["--out".into(), self.run_dir(e, r).display().to_string()]);
        for (flag, v) in [("--scale", self.scale), ("--duration", self.duration)] {
            if let Some(v) = v {
                a.extend([flag.into(), v.to_string()]);
            }
        }
        if let Some(c) = &entry.controller {
            a.extend(["--controller".into(), c.display().to_string()]);
        }
        for m in &entry.map {
            a.extend(["--map".into(), m.clone()]);
        }
        for s in &entry.set {
            a.extend(["--set".into(), s.clone()]);
        }
        if let Some(s) = self.step_timeout {
            a.extend(["--step-timeout".into(), s.to_string()]);
        }
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(dir: &Path, text: &str) -> Result<Board, String> {
        Board::parse(text, &dir.join("b.toml"))
    }

    const ENTRIES: &str = "[[entry]]\nname = \"a\"\n";

    #[test]
    fn a_board_reads_with_its_defaults_and_gives_each_run_its_arguments() {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("my_pi.fmu"), b"PK").unwrap();
        std::fs::write(d.path().join("quake.csv"), b"0,0\n1,1\n").unwrap();
        let b = parse(
            d.path(),
            r#"records = ["ElCentro", "quake.csv"]
scale = 0.8
trials = 2
duration = 12
timeout = 90
step_timeout = 10
[[entry]]
name = "seed-pi"
set = ["controller.mode=seed-pi"]
[[entry]]
name = "my-pi"
controller = "my_pi.fmu"
map = ["controller.u1=u[1]"]
set = ["controller.kp1=2.0"]
"#,
        )
        .unwrap();
        let abs = std::path::absolute(d.path()).unwrap();
        assert_eq!(b.out, abs.join("b_out"));
        assert!(b.workers >= 1);
        assert_eq!(b.records[0].name, "elcentro");
        assert_eq!(b.records[1].name, "quake");
        assert_eq!(
            b.records[1].arg,
            abs.join("quake.csv").display().to_string()
        );
        assert_eq!(
            (b.scale, b.trials, b.duration, b.timeout, b.step_timeout),
            (Some(0.8), Some(2), Some(12.0), 90.0, Some(10.0))
        );
        assert_eq!(b.entries[0].source(), "built-in");
        let fmu = abs.join("my_pi.fmu").display().to_string();
        assert_eq!(b.entries[1].source(), fmu);
        let out = abs.join("b_out/my-pi/quake").display().to_string();
        let rec = b.records[1].arg.clone();
        assert_eq!(
            b.run_args(1, 1),
            [
                "run",
                "--quiet",
                "--no-plots",
                "--record",
                &rec,
                "--trials",
                "2",
                "--out",
                &out,
                "--scale",
                "0.8",
                "--duration",
                "12",
                "--controller",
                &fmu,
                "--map",
                "controller.u1=u[1]",
                "--set",
                "controller.kp1=2.0",
                "--step-timeout",
                "10"
            ]
        );
        // the least board: one record, one entry; no optional argument
        let b = parse(
            d.path(),
            &format!("records = [\"kobe\"]\nout = \"x\"\n{ENTRIES}"),
        )
        .unwrap();
        assert_eq!(
            (b.timeout, b.trials, b.out.clone()),
            (DEFAULT_TIMEOUT_S, None, abs.join("x"))
        );
        assert_eq!(b.run_args(0, 0).len(), 7);
    }

    /// Each mistake is refused with the key it is in and what to write instead.
    #[test]
    fn bad_boards_name_the_key_and_the_remedy() {
        let d = tempfile::tempdir().unwrap();
        let r = "records = [\"kobe\"]\n";
        for (text, want) in [
            (
                format!("{r}colour = 1\n{ENTRIES}"),
                "key \"colour\" is not a board key; remove it",
            ),
            (
                format!("{r}{ENTRIES}contoller = \"x.fmu\"\n"),
                "entry 1 (\"a\"): key \"contoller\" is not a board key",
            ),
            (
                format!("{r}{ENTRIES}{ENTRIES}"),
                "has the name \"a\" twice (entries 1 and 2); give each entry its own name",
            ),
            (
                format!("records = []\n{ENTRIES}"),
                "key \"records\" is missing or empty: list at least one",
            ),
            (ENTRIES.to_string(), "key \"records\" is missing or empty"),
            (
                r.to_string(),
                "key \"entry\" is missing: add at least one controller",
            ),
            (
                format!("{r}trials = 0\n{ENTRIES}"),
                "key \"trials\" must be an integer of at least 1 (trial 0 is the nominal plant",
            ),
            (
                format!("{r}workers = 0\n{ENTRIES}"),
                "key \"workers\" must be an integer of at least 1",
            ),
            (
                format!("{r}timeout = -5\n{ENTRIES}"),
                "key \"timeout\" must be a positive number: timeout = 900",
            ),
            (
                format!("{r}scale = \"big\"\n{ENTRIES}"),
                "key \"scale\" must be a positive number",
            ),
            (
                format!("{r}{ENTRIES}controller = \"none.fmu\"\n"),
                "key \"controller\" names",
            ),
            (
                format!("{r}{ENTRIES}set = [\"controller.kp1\"]\n"),
                "key \"set\" has \"controller.kp1\": each must be INSTANCE.VARIABLE=VALUE",
            ),
            (
                format!("{r}{ENTRIES}map = [\"controller.u1=u[1]\"]\n"),
                "give the entry a controller = \"FMU\" too",
            ),
            (
                format!("records = [\"nowhere.csv\"]\n{ENTRIES}"),
                "neither a benchmark record (elcentro, kobe, morgan) nor a file",
            ),
            (
                format!("records = [\"kobe\", \"KOBE\"]\n{ENTRIES}"),
                "lists \"kobe\" twice",
            ),
            (
                format!("{r}[[entry]]\nname = \"../up\"\n"),
                "key \"name\" names a result folder",
            ),
            (
                format!("{r}[[entry]]\nset = []\n"),
                "entry 1: key \"name\" is missing",
            ),
            (
                format!("{r}entry = 3\n"),
                "key \"entry\" must be a list of tables: write [[entry]]",
            ),
            ("records = [".to_string(), "is not valid TOML"),
        ] {
            let e = parse(d.path(), &text).unwrap_err();
            assert!(e.contains(want) && e.contains("b.toml"), "{text}:\n{e}");
        }
        let e = parse(
            d.path(),
            &format!("{r}{ENTRIES}controller = \"none.fmu\"\n"),
        )
        .unwrap_err();
        assert!(e.contains("none.fmu, which does not exist; give the controller FMU's path relative to the board file"), "{e}");
    }
}
