//! A reader for the numeric arrays of MATLAB v5 `.mat` files (the format of the benchmark's
//! ground motion originals, `ElCentroAccelNoScaling.mat` ...).
//!
//! Layout (MathWorks, "MAT-File Format", level 5): a 128-byte header (text, subsystem offset,
//! version 0x0100, endian indicator `IM` for little-endian), then data elements, each an 8-byte
//! tag (type, byte count) or a 4-byte "small element" tag (count in the upper 16 bits) and data
//! padded to 8 bytes. `miCOMPRESSED` (15) elements hold one zlib-compressed element; `miMATRIX`
//! (14) elements hold array flags, dimensions, name and the real part, whose storage type may be
//! any numeric type (MATLAB stores a double array in a smaller type when the values fit).
//! Only real, non-sparse numeric arrays are returned; other arrays are skipped.

use std::io::Read;

const MI_INT8: u32 = 1;
const MI_INT32: u32 = 5;
const MI_UINT32: u32 = 6;
const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
/// Largest inflated element accepted (guards against a corrupt or hostile file).
const MAX_INFLATED: u64 = 256 << 20;
/// mxSPARSE_CLASS
const SPARSE_CLASS: u8 = 5;
const COMPLEX_FLAG: u32 = 0x0800;

/// A real numeric array: name, dimensions and values in column-major order, as f64.
#[derive(Clone, Debug, PartialEq)]
pub struct MatArray {
    pub name: String,
    pub dims: Vec<usize>,
    pub data: Vec<f64>,
}

#[derive(Clone, Copy)]
struct Endian(bool); // true = big endian

impl Endian {
    fn u32(self, b: &[u8]) -> u32 {
        let a = [b[0], b[1], b[2], b[3]];
        if self.0 {
            u32::from_be_bytes(a)
        } else {
            u32::from_le_bytes(a)
        }
    }
}

/// All real numeric arrays of a MAT v5 file's bytes.
pub fn read_arrays(bytes: &[u8]) -> Result<Vec<MatArray>, String> {
    if bytes.len() < 128 {
        return Err(format!(
            "{} bytes is too short for a MATLAB v5 .mat file (128-byte header)",
            bytes.len()
        ));
    }
    if bytes.starts_with(b"MATLAB 7.3") || bytes.starts_with(b"\x89HDF") {
        return Err(
            "MATLAB 7.3 (HDF5) .mat files are not supported; save with `save -v7` or \
                    `-v6`, or use the CSV file"
                .into(),
        );
    }
    let endian = match &bytes[126..128] {
        b"IM" => Endian(false),
        b"MI" => Endian(true),
        _ => {
            return Err(
                "not a MATLAB v5 .mat file (no endian indicator IM/MI at byte 126; \
                        MATLAB v4 files are not supported)"
                    .into(),
            )
        }
    };
    let mut out = Vec::new();
    parse_elements(&bytes[128..], endian, &mut out, 0)?;
    Ok(out)
}

/// One tag: (type, byte count, offset of data, offset of the next element).
fn tag(buf: &[u8], at: usize, e: Endian) -> Result<(u32, usize, usize, usize), String> {
    if buf.len() < at + 8 {
        if buf.len() >= at + 4 {
            // a small element needs 8 bytes too
            return Err(format!("truncated data element at byte {at}"));
        }
        return Err(format!("truncated data element tag at byte {at}"));
    }
    let first = e.u32(&buf[at..]);
    if first >> 16 != 0 {
        // small data element: 2 bytes count, 2 bytes type, then 4 bytes of data
        let (count, ty) = ((first >> 16) as usize, first & 0xffff);
        if count > 4 {
            return Err(format!(
                "bad small data element at byte {at} ({count} bytes > 4)"
            ));
        }
        return Ok((ty, count, at + 4, at + 8));
    }
    let count = e.u32(&buf[at + 4..]) as usize;
    let data = at + 8;
    let end = data
        .checked_add(count)
        .filter(|&x| x <= buf.len())
        .ok_or_else(|| format!("data element at byte {at} claims {count} bytes past the end of the file (truncated?)"))?;
    // compressed elements are not padded; others are padded to 8 bytes
    let next = if first == MI_COMPRESSED {
        end
    } else {
        end.div_ceil(8) * 8
    };
    Ok((first, count, data, next.min(buf.len())))
}

fn parse_elements(
    buf: &[u8],
    e: Endian,
    out: &mut Vec<MatArray>,
    depth: u32,
) -> Result<(), String> {
    if depth > 4 {
        return Err("nested compressed elements are too deep (corrupt file?)".into());
    }
    let mut at = 0;
    while at + 8 <= buf.len() {
        let (ty, count, data, next) = tag(buf, at, e)?;
        let body = &buf[data..data + count];
        match ty {
            MI_COMPRESSED => {
                let mut inflated = Vec::new();
                flate2::read::ZlibDecoder::new(body)
                    .take(MAX_INFLATED + 1)
                    .read_to_end(&mut inflated)
                    .map_err(|err| {
                        format!("compressed element at byte {at}: cannot inflate ({err})")
                    })?;
                if inflated.len() as u64 > MAX_INFLATED {
                    return Err(format!(
                        "compressed element at byte {at} inflates to more than {MAX_INFLATED} bytes"
                    ));
                }
                parse_elements(&inflated, e, out, depth + 1)?;
            }
            MI_MATRIX => {
                if let Some(a) =
                    parse_matrix(body, e).map_err(|err| format!("array at byte {at}: {err}"))?
                {
                    out.push(a);
                }
            }
            _ => {} // other top-level elements carry nothing we read
        }
        at = next;
    }
    Ok(())
}

/// A real numeric matrix, or None for the kinds we skip (sparse, cell, struct, char ...).
fn parse_matrix(buf: &[u8], e: Endian) -> Result<Option<MatArray>, String> {
    if buf.is_empty() {
        return Ok(None); // an empty miMATRIX is an empty array
    }
    let (ty, count, data, next) = tag(buf, 0, e)?;
    if ty != MI_UINT32 || count < 8 {
        return Err("array flags sub-element missing".into());
    }
    let flags = e.u32(&buf[data..]);
    let class = (flags & 0xff) as u8;
    // numeric classes: double 6, single 7, int8..uint64 8..15
    if !(6..=15).contains(&class) || class == SPARSE_CLASS {
        return Ok(None);
    }
    if flags & COMPLEX_FLAG != 0 {
        return Err("complex arrays are not supported".into());
    }
    let (ty, count, data, next2) = tag(buf, next, e)?;
    if ty != MI_INT32 || !count.is_multiple_of(4) || count == 0 {
        return Err("dimensions sub-element missing".into());
    }
    let dims: Vec<usize> = (0..count / 4)
        .map(|i| e.u32(&buf[data + 4 * i..]) as i32)
        .map(|d| usize::try_from(d).map_err(|_| format!("negative dimension {d}")))
        .collect::<Result<_, _>>()?;
    let (ty, count, data, next3) = tag(buf, next2, e)?;
    if ty != MI_INT8 {
        return Err("array name sub-element missing".into());
    }
    let name = String::from_utf8_lossy(&buf[data..data + count]).into_owned();
    let numel: usize = dims.iter().product();
    let (ty, count, data, _) =
        tag(buf, next3, e).map_err(|err| format!("{name}: real part missing ({err})"))?;
    let values =
        decode_numbers(&buf[data..data + count], ty, e).map_err(|err| format!("{name}: {err}"))?;
    if values.len() != numel {
        return Err(format!(
            "{name}: {} values for dimensions {dims:?} ({numel} expected)",
            values.len()
        ));
    }
    Ok(Some(MatArray {
        name,
        dims,
        data: values,
    }))
}

fn decode_numbers(b: &[u8], ty: u32, e: Endian) -> Result<Vec<f64>, String> {
    let width = match ty {
        1 | 2 => 1,
        3 | 4 => 2,
        5..=7 => 4,
        9 | 12 | 13 => 8,
        _ => return Err(format!("unsupported numeric storage type {ty}")),
    };
    if !b.len().is_multiple_of(width) {
        return Err(format!(
            "{} bytes is not a whole number of {width}-byte values",
            b.len()
        ));
    }
    let fix = |c: &[u8]| -> Vec<u8> {
        let mut v = c.to_vec();
        if e.0 {
            v.reverse(); // to little endian
        }
        v
    };
    Ok(b.chunks_exact(width)
        .map(|c| {
            let c = fix(c);
            match ty {
                1 => c[0] as i8 as f64,
                2 => c[0] as f64,
                3 => i16::from_le_bytes([c[0], c[1]]) as f64,
                4 => u16::from_le_bytes([c[0], c[1]]) as f64,
                5 => i32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                6 => u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                7 => f32::from_le_bytes([c[0], c[1], c[2], c[3]]) as f64,
                9 => f64::from_le_bytes(c[..8].try_into().unwrap()),
                12 => i64::from_le_bytes(c[..8].try_into().unwrap()) as f64,
                _ => u64::from_le_bytes(c[..8].try_into().unwrap()) as f64,
            }
        })
        .collect())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use std::io::Write;

    /// Element bytes (tag + data padded to 8), little endian.
    fn element(ty: u32, data: &[u8]) -> Vec<u8> {
        let mut v = ty.to_le_bytes().to_vec();
        v.extend((data.len() as u32).to_le_bytes());
        v.extend(data);
        while !v.len().is_multiple_of(8) {
            v.push(0);
        }
        v
    }

    /// An uncompressed MAT v5 file holding one double array (written from the format
    /// description, independently of the reader).
    pub(crate) fn mat_file(
        name: &str,
        rows: usize,
        cols: usize,
        colmajor: &[f64],
        compress: bool,
    ) -> Vec<u8> {
        let mut body = element(MI_UINT32, &[6, 0, 0, 0, 0, 0, 0, 0]);
        let mut dims = (rows as i32).to_le_bytes().to_vec();
        dims.extend((cols as i32).to_le_bytes());
        body.extend(element(MI_INT32, &dims));
        body.extend(element(MI_INT8, name.as_bytes()));
        let d: Vec<u8> = colmajor.iter().flat_map(|x| x.to_le_bytes()).collect();
        body.extend(element(9, &d));
        let matrix = element(MI_MATRIX, &body);
        let mut file = vec![b' '; 116];
        file[..19].copy_from_slice(b"MATLAB 5.0 MAT-file");
        file.extend([0u8; 8]);
        file.extend(0x0100u16.to_le_bytes());
        file.extend(b"IM");
        if compress {
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
            z.write_all(&matrix).unwrap();
            let z = z.finish().unwrap();
            file.extend(MI_COMPRESSED.to_le_bytes());
            file.extend((z.len() as u32).to_le_bytes());
            file.extend(z);
        } else {
            file.extend(matrix);
        }
        file
    }

    #[test]
    fn reads_plain_and_compressed() {
        let data = [0.0, 1.5, 0.02, -2.25, 0.04, 3.0];
        for compress in [false, true] {
            let a = read_arrays(&mat_file("Acc", 2, 3, &data, compress)).unwrap();
            assert_eq!(
                a,
                vec![MatArray {
                    name: "Acc".into(),
                    dims: vec![2, 3],
                    data: data.to_vec()
                }]
            );
        }
    }

    #[test]
    fn reads_the_benchmark_files() {
        let dir = crate::data::BenchmarkDir::locate(None).unwrap();
        let p = dir
            .file("ground_motions/ElCentroAccelNoScaling.mat")
            .unwrap();
        let a = read_arrays(&std::fs::read(p).unwrap()).unwrap();
        assert_eq!(a.len(), 1);
        assert_eq!(
            (a[0].name.as_str(), a[0].dims.as_slice()),
            ("ElCentroAccel", &[2, 2060][..])
        );
        assert_eq!(a[0].data[2], 0.02); // t of the second sample
    }

    #[test]
    fn rejects_bad_files() {
        assert!(read_arrays(b"short").unwrap_err().contains("too short"));
        let mut f = mat_file("A", 2, 2, &[1.0, 2.0, 3.0, 4.0], false);
        f[126] = b'X';
        assert!(read_arrays(&f).unwrap_err().contains("endian"));
        let f = mat_file("A", 2, 2, &[1.0, 2.0, 3.0, 4.0], false);
        let e = read_arrays(&f[..f.len() - 12]).unwrap_err();
        assert!(e.contains("truncated") || e.contains("past the end"), "{e}");
        let mut f = mat_file("A", 2, 2, &[1.0, 2.0, 3.0, 4.0], true);
        let n = f.len();
        f[n - 10] ^= 0xff;
        f[n - 11] ^= 0xff;
        assert!(read_arrays(&f).is_err());
    }
}
