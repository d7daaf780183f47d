//! Aggregation and ranks of a leaderboard. Per entry, over every trial of every record it
//! ran: for each index entry ([`columns`]: J1_act1 .. J10_theta3) the mean, the worst
//! (largest |value| for the delays J1 and J4, largest value for the error indices) and the
//! ranking key (mean |value| for the delays, the mean for the errors); a value that is not
//! defined (NaN, `null` in indices.json) is left out. Ranks: 1 = the smallest key; equal
//! keys share a rank (1, 2, 2, 4). An entry that has a failed run, or no value for the index,
//! is "marked": it ranks after every unmarked entry (those with a value by their key, then
//! those without). The overall rank is by the mean J2 over both actuators, marked the same
//! way.

use serde::Serialize;

use crate::indices::Indices;

pub use crate::index_columns::{columns, Column};

/// The name of the column of J2 of actuator `k` (0, 1): the overall key's.
fn j2(k: usize) -> String {
    format!("J2_act{}", k + 1)
}

/// One index entry over a set of trials.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stat {
    pub mean: f64,
    /// The largest |value| (with its sign) of a delay, the largest value of an error.
    pub worst: f64,
    /// The ranking key: mean |value| of a delay, the mean of an error.
    pub key: f64,
    /// How many trials gave a value.
    pub values: usize,
}

/// Column `c` over `trials` (NaN everywhere when none gives a value).
pub fn stat(c: &Column, trials: &[&Indices]) -> Stat {
    let v: Vec<f64> = trials
        .iter()
        .filter_map(|t| t.lists()[c.index].get(c.entry).copied())
        .filter(|x| x.is_finite())
        .collect();
    if v.is_empty() {
        return Stat {
            mean: f64::NAN,
            worst: f64::NAN,
            key: f64::NAN,
            values: 0,
        };
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let (worst, key) = if c.delay {
        let w = v
            .iter()
            .copied()
            .fold(0.0f64, |w, x| if x.abs() > w.abs() { x } else { w });
        (w, v.iter().map(|x| x.abs()).sum::<f64>() / n)
    } else {
        (v.iter().copied().fold(f64::NEG_INFINITY, f64::max), mean)
    };
    Stat {
        mean,
        worst,
        key,
        values: v.len(),
    }
}

/// Every column over `trials`.
pub fn stats(columns: &[Column], trials: &[&Indices]) -> Vec<Stat> {
    columns.iter().map(|c| stat(c, trials)).collect()
}

/// Competition ranks (1 = best) of `keys`, each (key, marked): unmarked finite keys first,
/// smallest first, then marked finite keys, then the rest (NaN) sharing the last rank.
pub fn ranks(keys: &[(f64, bool)]) -> Vec<usize> {
    let class = |(k, marked): (f64, bool)| match (k.is_finite(), marked) {
        (true, false) => 0,
        (true, true) => 1,
        (false, _) => 2,
    };
    let before = |a: (f64, bool), b: (f64, bool)| {
        let (ca, cb) = (class(a), class(b));
        ca < cb || (ca == cb && ca < 2 && a.0 < b.0)
    };
    keys.iter()
        .map(|&k| 1 + keys.iter().filter(|&&o| before(o, k)).count())
        .collect()
}

/// What one entry's runs gave.
pub struct Runs<'a> {
    /// Every trial of every run that succeeded.
    pub trials: Vec<&'a Indices>,
    pub ok: usize,
    pub failed: usize,
}

/// A rank, marked when it comes from a failed run or a missing value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Rank {
    pub rank: usize,
    pub marked: bool,
}

impl Rank {
    /// "3", or "3*" when marked.
    pub fn text(&self) -> String {
        format!("{}{}", self.rank, if self.marked { "*" } else { "" })
    }
}

/// One entry's place on the board.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Standing {
    /// Position of the entry in the board file.
    pub entry: usize,
    /// By the overall key.
    pub rank: Rank,
    /// The mean J2 over both actuators [%].
    pub overall: f64,
    pub runs_ok: usize,
    pub runs_failed: usize,
    /// Per column (of [`columns`]).
    pub stats: Vec<Stat>,
    pub ranks: Vec<Rank>,
}

/// The standings of the entries (`runs` in board order), best first (ties in board order).
pub fn standings(columns: &[Column], runs: &[Runs]) -> Vec<Standing> {
    let stats: Vec<Vec<Stat>> = runs
        .iter()
        .map(|r| self::stats(columns, &r.trials))
        .collect();
    let mark = |e: usize, key: f64| runs[e].failed > 0 || !key.is_finite();
    let col = |name: &str| columns.iter().position(|c| c.name == name);
    let overall: Vec<f64> = stats
        .iter()
        .map(|s| match (col(&j2(0)), col(&j2(1))) {
            (Some(a), Some(b)) => (s[a].mean + s[b].mean) / 2.0,
            _ => f64::NAN,
        })
        .collect();
    let rank_of = |keys: Vec<f64>| -> Vec<Rank> {
        let keyed: Vec<(f64, bool)> = keys
            .iter()
            .enumerate()
            .map(|(e, &k)| (k, mark(e, k)))
            .collect();
        ranks(&keyed)
            .into_iter()
            .zip(&keyed)
            .map(|(rank, &(_, marked))| Rank { rank, marked })
            .collect()
    };
    let per_column: Vec<Vec<Rank>> = (0..columns.len())
        .map(|c| rank_of(stats.iter().map(|s| s[c].key).collect()))
        .collect();
    let mut out: Vec<Standing> = rank_of(overall.clone())
        .into_iter()
        .enumerate()
        .map(|(e, rank)| Standing {
            entry: e,
            rank,
            overall: overall[e],
            runs_ok: runs[e].ok,
            runs_failed: runs[e].failed,
            stats: stats[e].clone(),
            ranks: per_column.iter().map(|r| r[e]).collect(),
        })
        .collect();
    out.sort_by_key(|s| (s.rank.rank, s.entry));
    out
}

#[cfg(test)]
mod tests {
    use super::super::tests::trial;
    use super::*;

    #[test]
    fn the_columns_are_the_24_index_entries_in_indices_json_order() {
        let c = columns();
        let names: Vec<&str> = c.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names.len(), 24);
        assert_eq!(&names[..3], ["J1_act1", "J1_act2", "J2_act1"]);
        assert_eq!(&names[8..10], ["J5_x27", "J5_theta21"]);
        assert_eq!(
            &names[14..18],
            ["J8_x26", "J8_theta22", "J8_x13", "J8_theta3"]
        );
        assert_eq!(names[23], "J10_theta3");
        assert_eq!((c[14].index, c[14].entry, c[14].unit), (7, 0, "%"));
        assert!(c[0].delay && c[7].delay && !c[2].delay);
    }

    #[test]
    fn delays_are_ranked_by_their_size_and_errors_by_their_mean() {
        let c = columns();
        let (a, b, nan) = (
            trial([-4.0, 1.0], [2.0, 6.0]),
            trial([2.0, 3.0], [4.0, f64::NAN]),
            f64::NAN,
        );
        let s = stats(&c, &[&a, &b]);
        // J1 act1: -4 and 2: mean -1, worst -4 (largest size), key mean |v| = 3
        assert_eq!(
            (s[0].mean, s[0].worst, s[0].key, s[0].values),
            (-1.0, -4.0, 3.0, 2)
        );
        // J2 act1: 2 and 4: mean = key = 3, worst 4; act2: NaN left out
        assert_eq!((s[2].mean, s[2].worst, s[2].key), (3.0, 4.0, 3.0));
        assert_eq!((s[3].mean, s[3].values), (6.0, 1));
        let none = stat(&c[0], &[&trial([nan, nan], [1.0, 1.0])]);
        assert!(none.mean.is_nan() && none.worst.is_nan() && none.values == 0);
    }

    #[test]
    fn ranks_share_ties_and_put_marked_and_missing_last() {
        let nan = f64::NAN;
        assert_eq!(
            ranks(&[(3.0, false), (1.0, false), (2.0, false)]),
            [3, 1, 2]
        );
        assert_eq!(
            ranks(&[(1.0, false), (2.0, false), (2.0, false), (3.0, false)]),
            [1, 2, 2, 4]
        );
        // a marked entry is behind every unmarked one however small its key; NaN behind all
        assert_eq!(
            ranks(&[
                (0.1, true),
                (5.0, false),
                (nan, true),
                (9.0, false),
                (0.2, true)
            ]),
            [3, 1, 5, 2, 4]
        );
        assert_eq!(ranks(&[(nan, false), (nan, true)]), [1, 1]);
    }

    #[test]
    fn standings_rank_by_the_mean_j2_and_mark_entries_with_a_failed_run() {
        let c = columns();
        // "a": J2 means 3 and 5 -> overall 4; "b": 1 and 1 -> 1 (best) but one run failed;
        // "c": 2 and 4 -> 3; "d": every run failed
        let (a1, a2) = (
            trial([1.0, 1.0], [2.0, 4.0]),
            trial([-3.0, 1.0], [4.0, 6.0]),
        );
        let b1 = trial([0.5, 0.5], [1.0, 1.0]);
        let c1 = trial([2.0, 2.0], [2.0, 4.0]);
        let runs = [
            Runs {
                trials: vec![&a1, &a2],
                ok: 2,
                failed: 0,
            },
            Runs {
                trials: vec![&b1],
                ok: 1,
                failed: 1,
            },
            Runs {
                trials: vec![&c1],
                ok: 1,
                failed: 0,
            },
            Runs {
                trials: vec![],
                ok: 0,
                failed: 2,
            },
        ];
        let s = standings(&c, &runs);
        let order: Vec<(usize, String, f64)> = s
            .iter()
            .map(|s| (s.entry, s.rank.text(), s.overall))
            .collect();
        assert_eq!(
            order[..3],
            [
                (2, "1".into(), 3.0),
                (0, "2".into(), 4.0),
                (1, "3*".into(), 1.0)
            ]
        );
        assert_eq!((order[3].0, order[3].1.as_str()), (3, "4*"));
        assert!(order[3].2.is_nan());
        // J1 act1 by mean |value|: a 2, b 0.5 (marked), c 2 -> a and c share 1
        let j1: Vec<String> = s.iter().map(|s| s.ranks[0].text()).collect();
        assert_eq!(j1, ["1", "1", "3*", "4*"]);
        assert_eq!((s[1].stats[0].mean, s[1].stats[0].worst), (-1.0, -3.0));
        assert_eq!((s[2].runs_ok, s[2].runs_failed), (1, 1));
    }
}
