//! Results of a run as a table: `time` first, then one column per recorded variable, one row
//! per communication point; written and read as CSV with the shortest round-trip text of each
//! double (the ryu crate's layout), so a file reads back bit for bit.

use crate::error::Error;
/// Recorded results: `columns[0]` is `time`; `data` is row-major.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    pub columns: Vec<String>,
    pub data: Vec<f64>,
}

impl Recording {
    /// An empty recording with room for `rows` rows of `columns` (no reallocation while a run
    /// records), in the memory of `buffer` (emptied first) where it has room, so that its pages
    /// need not be mapped again. Fresh memory is touched here, before the run: a real-time loop
    /// takes no page faults (the usual practice of real-time controllers, which lock and
    /// pre-fault their memory), and the co-simulation loop only writes to mapped memory. On
    /// Linux the buffer is offered to transparent huge pages (`madvise`) first, so that mapping
    /// a whole record's rows (tens of MB) takes a few faults instead of thousands.
    pub fn reusing(mut buffer: Vec<f64>, columns: Vec<String>, rows: usize) -> Recording {
        buffer.clear();
        let need = columns.len() * rows;
        if buffer.capacity() < need {
            buffer = Vec::with_capacity(need);
            advise_huge_pages(&buffer);
            // touch every page now (a recycled buffer's pages are mapped already)
            buffer.resize(need, 0.0);
            buffer.clear();
        }
        Recording {
            columns,
            data: buffer,
        }
    }

    pub fn rows(&self) -> usize {
        if self.columns.is_empty() {
            0
        } else {
            self.data.len() / self.columns.len()
        }
    }
    /// One column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|c| c == name)?;
        let n = self.columns.len();
        Some(self.data.iter().skip(j).step_by(n).copied().collect())
    }
    /// Replace column `name` with `values` (one per row), or append it when there is none;
    /// an error when `values` has not one value per row.
    pub fn set_column(&mut self, name: &str, values: &[f64]) -> Result<(), Error> {
        let rows = self.rows();
        if values.len() != rows {
            return Err(Error::Recording {
                column: name.to_string(),
                message: format!("column {name}: {} values for {rows} rows", values.len()),
            });
        }
        if let Some(j) = self.columns.iter().position(|c| c == name) {
            let n = self.columns.len();
            for (k, v) in values.iter().enumerate() {
                self.data[k * n + j] = *v;
            }
            return Ok(());
        }
        let n = self.columns.len();
        let mut data = Vec::with_capacity(rows * (n + 1));
        for (k, v) in values.iter().enumerate() {
            data.extend_from_slice(&self.data[k * n..(k + 1) * n]);
            data.push(*v);
        }
        self.columns.push(name.to_string());
        self.data = data;
        Ok(())
    }
    /// Every `k`-th row, from the first (`k` = 0 or 1: all rows).
    pub fn every(&self, k: usize) -> Recording {
        let n = self.columns.len().max(1);
        Recording {
            columns: self.columns.clone(),
            data: self
                .data
                .chunks(n)
                .step_by(k.max(1))
                .flatten()
                .copied()
                .collect(),
        }
    }

    /// `time` and the columns `names`, in that order; an error names a column that is not
    /// here.
    pub fn select(&self, names: &[String]) -> Result<Recording, Error> {
        let mut at = vec![0];
        for name in names {
            let j =
                self.columns
                    .iter()
                    .position(|c| c == name)
                    .ok_or_else(|| Error::Recording {
                        column: name.clone(),
                        message: format!(
                            "there is no column {name:?}; the columns are {}",
                            self.columns.join(", ")
                        ),
                    })?;
            at.push(j);
        }
        let n = self.columns.len().max(1);
        Ok(Recording {
            columns: at.iter().map(|&j| self.columns[j].clone()).collect(),
            data: self
                .data
                .chunks(n)
                .flat_map(|row| at.iter().map(move |&j| row[j]))
                .collect(),
        })
    }

    /// Read a results CSV written by [`Recording::write_csv`] (or any CSV with a header line
    /// and numeric rows); errors name the line.
    pub fn read_csv(path: &std::path::Path) -> Result<Recording, Error> {
        let what = path.display();
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::io(path, format!("cannot read {what}: {e}")))?;
        let mut lines = text.lines();
        let header = lines
            .next()
            .ok_or_else(|| Error::io(path, format!("{what} is empty")))?;
        let columns: Vec<String> = header.split(',').map(|c| c.trim().to_string()).collect();
        let mut data = Vec::new();
        for (i, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let before = data.len();
            for f in line.split(',') {
                data.push(f.trim().parse::<f64>().map_err(|_| {
                    Error::io(
                        path,
                        format!("{what} line {}: {f:?} is not a number", i + 2),
                    )
                })?);
            }
            if data.len() - before != columns.len() {
                return Err(Error::io(
                    path,
                    format!(
                        "{what} line {}: {} fields, the header has {}",
                        i + 2,
                        data.len() - before,
                        columns.len()
                    ),
                ));
            }
        }
        Ok(Recording { columns, data })
    }

    /// Write CSV: a header line, then one line per row, numbers in Rust's shortest
    /// round-trip form (ryu), so that the file reads back bit for bit.
    pub fn write_csv(&self, path: &std::path::Path) -> Result<(), Error> {
        use std::io::Write;
        let f = std::fs::File::create(path)
            .map_err(|e| Error::io(path, format!("cannot write {}: {e}", path.display())))?;
        let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
        let mut buf = ryu::Buffer::new();
        let err =
            |e: std::io::Error| Error::io(path, format!("cannot write {}: {e}", path.display()));
        writeln!(w, "{}", self.columns.join(",")).map_err(err)?;
        for row in self.data.chunks(self.columns.len().max(1)) {
            for (j, x) in row.iter().enumerate() {
                if j > 0 {
                    w.write_all(b",").map_err(err)?;
                }
                w.write_all(buf.format(*x).as_bytes()).map_err(err)?;
            }
            w.write_all(b"\n").map_err(err)?;
        }
        w.flush().map_err(err)
    }
}

/// `madvise(MADV_HUGEPAGE)` over the 2 MiB pages inside the buffer's capacity (a hint: an
/// error only means the kernel keeps small pages).
#[cfg(target_os = "linux")]
fn advise_huge_pages(data: &Vec<f64>) {
    const HUGE: usize = 2 << 20;
    let start = data.as_ptr() as usize;
    let end = start + data.capacity() * std::mem::size_of::<f64>();
    let (first, last) = (start.div_ceil(HUGE) * HUGE, end / HUGE * HUGE);
    if last > first {
        // SAFETY: the range lies inside this Vec's allocation and madvise only changes how the
        // kernel backs it; no memory is read or written.
        unsafe {
            libc::madvise(
                first as *mut libc::c_void,
                last - first,
                libc::MADV_HUGEPAGE,
            )
        };
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge_pages(_: &Vec<f64>) {}
