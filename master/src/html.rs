//! HTML building blocks of the run report (report.rs) and the sweep summary (batch.rs): text
//! escaping, the page frame with its inline style sheet, PNG files as data URIs, tables, and
//! the inline script that sorts a table by the clicked column. Pages made of these need no
//! network and no other file: no external scripts, style sheets or fonts.

use base64::Engine;

/// `s` with the five HTML-special characters replaced by entities.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em auto;max-width:1250px;color:#222;padding:0 1em}\
table{border-collapse:collapse;margin:.6em 0 1.2em}td,th{border:1px solid #bbb;padding:.25em .6em;text-align:right}\
th{background:#eef}td:first-child,th:first-child{text-align:left}tr:nth-child(even) td{background:#f8f8f8}\
table.sortable th{cursor:pointer}table.sortable th:after{content:' \\2195';color:#889}\
img{max-width:100%;border:1px solid #ddd;margin:.4em 0}figure{margin:0 0 1em}figcaption{font-size:.9em;color:#555}\
code,pre{background:#f4f4f4;padding:.1em .3em}pre{white-space:pre-wrap;padding:.5em}.note{color:#555;font-size:.9em}";

/// Sorts a `table.sortable` by the clicked header: numbers numerically, other text
/// alphabetically, empty cells last; a second click reverses the order.
const SORT_SCRIPT: &str = r#"<script>
document.querySelectorAll('table.sortable').forEach(function (t) {
  t.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      var body = t.tBodies[0], rows = Array.prototype.slice.call(body.rows);
      var dir = th.dataset.dir === 'asc' ? -1 : 1; th.dataset.dir = dir === 1 ? 'asc' : 'desc';
      var key = function (r) { var s = r.cells[col].textContent.trim(), n = parseFloat(s);
        return s === '' ? null : (isNaN(n) || !isFinite(s) ? s : n); };
      rows.sort(function (a, b) { var x = key(a), y = key(b);
        if (x === null || y === null) return (x === null) - (y === null);
        if (typeof x === typeof y) return (x < y ? -1 : x > y ? 1 : 0) * dir;
        return (typeof x === 'number' ? -1 : 1) * dir; });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
</script>"#;

/// A whole page: `body` (HTML) under an `<h1>` of `title`, with the sort script when a table
/// is sortable.
pub fn page(title: &str, body: &str) -> String {
    let script = if body.contains("class=\"sortable\"") {
        SORT_SCRIPT
    } else {
        ""
    };
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\n<style>{STYLE}</style></head>\n<body><h1>{t}</h1>\n{body}\n{script}</body></html>\n",
        t = escape(title)
    )
}

/// A figure with the PNG file at `path` inline (a base64 data URI) and `caption` below it.
pub fn png_figure(path: &std::path::Path, caption: &str) -> Result<String, String> {
    let bytes =
        std::fs::read(path).map_err(|e| format!("cannot read plot {}: {e}", path.display()))?;
    Ok(format!(
        "<figure><img alt=\"{c}\" src=\"data:image/png;base64,{}\"><figcaption>{c}</figcaption></figure>\n",
        base64::engine::general_purpose::STANDARD.encode(bytes),
        c = escape(caption)
    ))
}

/// A table of text cells (escaped here); `sortable` adds the click-to-sort header.
pub fn table(header: &[String], rows: &[Vec<String>], sortable: bool) -> String {
    let mut s = String::from(if sortable {
        "<table class=\"sortable\"><thead><tr>"
    } else {
        "<table><thead><tr>"
    });
    for h in header {
        s += &format!("<th>{}</th>", escape(h));
    }
    s += "</tr></thead><tbody>\n";
    for r in rows {
        s += "<tr>";
        for c in r {
            s += &format!("<td>{}</td>", escape(c));
        }
        s += "</tr>\n";
    }
    s + "</tbody></table>\n"
}

/// A number with `digits` decimals, or "-" for NaN (an index that is not defined).
pub fn number(v: f64, digits: usize) -> String {
    if v.is_finite() {
        format!("{v:.digits$}")
    } else {
        "-".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_the_script_comes_only_with_a_sortable_table() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
        let t = table(&["a<b".into()], &[vec!["1 & 2".into()]], true);
        assert!(
            t.contains("<th>a&lt;b</th>") && t.contains("<td>1 &amp; 2</td>"),
            "{t}"
        );
        assert!(page("x", &t).contains("querySelectorAll('table.sortable')"));
        assert!(!page("x", &table(&[], &[], false)).contains("<script>"));
        assert!(page("R & D", "").contains("<title>R &amp; D</title>"));
        assert_eq!(number(f64::NAN, 2), "-");
        assert_eq!(number(1.0 / 3.0, 3), "0.333");
    }

    #[test]
    fn a_png_becomes_a_data_uri() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.png");
        std::fs::write(&p, b"\x89PNG").unwrap();
        let f = png_figure(&p, "cap").unwrap();
        assert!(f.contains("src=\"data:image/png;base64,iVBORw==\""), "{f}");
        assert!(png_figure(&d.path().join("none.png"), "x")
            .unwrap_err()
            .contains("cannot read plot"));
    }
}
