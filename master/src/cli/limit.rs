//! `--limit INSTANCE.OUTPUT=[MIN:]MAX`: a user's interlock on one Real output
//! (marths_host::Limit). `MAX` alone is symmetric, |value| <= |MAX|; `MIN:MAX` is kept as given
//! (one side may be an infinity, `-inf:10`); NaN and MIN > MAX are refused.

use marths_host::Limit;

/// Parse `INSTANCE.OUTPUT=MAX` (|value| <= MAX) or `INSTANCE.OUTPUT=MIN:MAX`.
pub fn parse(text: &str) -> Result<Limit, String> {
    let bad = |why: &str| {
        format!("--limit {text:?}: {why}; write INSTANCE.OUTPUT=MAX or INSTANCE.OUTPUT=MIN:MAX")
    };
    let (name, range) = text.split_once('=').ok_or_else(|| bad("no '='"))?;
    let (instance, variable) = name
        .split_once('.')
        .ok_or_else(|| bad("no INSTANCE. before the output"))?;
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| !x.is_nan())
            .ok_or_else(|| bad("not a number"))
    };
    let (lo, hi) = match range.split_once(':') {
        Some((a, b)) => (num(a)?, num(b)?),
        None => {
            let m = num(range)?;
            (-m.abs(), m.abs())
        }
    };
    if lo > hi {
        return Err(bad("MIN is above MAX"));
    }
    Ok(Limit {
        instance: instance.to_string(),
        variable: variable.to_string(),
        lo,
        hi,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--limit`: MAX is symmetric, MIN:MAX is kept as given (asymmetric, one-sided with an
    /// infinity), and each malformed text is refused naming what is wrong and the syntax.
    #[test]
    fn limits_parse_max_and_min_max_and_name_what_is_wrong() {
        let l = parse("plant.load1=1500").unwrap();
        assert_eq!(
            (l.instance.as_str(), l.variable.as_str()),
            ("plant", "load1")
        );
        assert_eq!((l.lo, l.hi), (-1500.0, 1500.0));
        assert_eq!(
            (parse("a.b=-7").unwrap().lo, parse("a.b=-7").unwrap().hi),
            (-7.0, 7.0)
        );
        let l = parse("controller.u1=-2.5:40").unwrap();
        assert_eq!((l.lo, l.hi), (-2.5, 40.0));
        let l = parse("plant.stroke1=-inf:10").unwrap();
        assert_eq!((l.lo, l.hi), (f64::NEG_INFINITY, 10.0));
        for (text, why) in [
            ("plant.load1", "no '='"),
            ("load1=5", "no INSTANCE. before the output"),
            ("plant.load1=lots", "not a number"),
            ("plant.load1=NaN", "not a number"),
            ("plant.load1=1:x", "not a number"),
            ("plant.load1=5:-5", "MIN is above MAX"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(
                e.contains(why)
                    && e.contains("write INSTANCE.OUTPUT=MAX or INSTANCE.OUTPUT=MIN:MAX"),
                "{text}: {e}"
            );
        }
    }
}
