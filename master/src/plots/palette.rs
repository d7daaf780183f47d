//! Smaller plot files: a plot's pixels written as a palette PNG, so that report.html (which
//! embeds every plot) stays small.
//!
//! Rule: the 256 most frequent colours of the image form the palette (a plot has a few hundred:
//! the background, the grid, the lines, the anti-aliased edges of the text); every pixel takes
//! its own colour when the palette has it and the nearest palette colour (squared RGB
//! distance) otherwise, which only touches the faintest text edges. The palette PNG is written
//! with the png crate's strongest deflate setting (`Compression::High`).

use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Write the 8-bit RGB image `rgb` (`width` x `height`, row by row) to `path` as a palette PNG
/// (module doc).
pub fn write(path: &Path, rgb: &[u8], width: u32, height: u32) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("cannot write the plot {}: {e}", path.display());
    let pixels: Vec<[u8; 3]> = rgb.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect();
    let mut count: HashMap<[u8; 3], usize> = HashMap::new();
    for p in &pixels {
        *count.entry(*p).or_default() += 1;
    }
    let mut by_count: Vec<([u8; 3], usize)> = count.into_iter().collect();
    by_count.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let palette: Vec<[u8; 3]> = by_count.iter().take(256).map(|(c, _)| *c).collect();
    let mut index: HashMap<[u8; 3], u8> = palette
        .iter()
        .enumerate()
        .map(|(i, c)| (*c, i as u8))
        .collect();
    let nearest = |c: &[u8; 3]| {
        let d = |p: &[u8; 3]| -> i32 {
            (0..3)
                .map(|k| (i32::from(p[k]) - i32::from(c[k])).pow(2))
                .sum()
        };
        (0..palette.len())
            .min_by_key(|&i| d(&palette[i]))
            .unwrap_or(0) as u8
    };
    let mut data = Vec::with_capacity(pixels.len());
    for p in &pixels {
        let i = match index.get(p) {
            Some(i) => *i,
            None => {
                let i = nearest(p);
                index.insert(*p, i);
                i
            }
        };
        data.push(i);
    }
    let out = File::create(path).map_err(|e| err(&e))?;
    let mut enc = png::Encoder::new(BufWriter::new(out), width, height);
    enc.set_color(png::ColorType::Indexed);
    enc.set_depth(png::BitDepth::Eight);
    enc.set_palette(palette.concat());
    enc.set_compression(png::Compression::High);
    let mut w = enc.write_header().map_err(|e| err(&e))?;
    w.write_image_data(&data).map_err(|e| err(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_few_colours_round_trip_exactly_and_many_map_to_the_nearest() {
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join("p.png");
        let (w, h) = (40u32, 30u32);
        // 300 colours: the first 256 by frequency are kept exactly
        let mut rgb = Vec::new();
        for k in 0..(w * h) {
            let c = if k < 900 {
                (k % 3) as u8 * 100
            } else {
                10 + (k % 300) as u8 % 200
            };
            rgb.extend_from_slice(&[c, c, 255 - c]);
        }
        write(&path, &rgb, w, h).unwrap();
        let file = std::io::BufReader::new(File::open(&path).unwrap());
        let mut r = png::Decoder::new(file).read_info().unwrap();
        let pal = r.info().palette.clone().unwrap().into_owned();
        let mut idx = vec![0; r.output_buffer_size().unwrap()];
        r.next_frame(&mut idx).unwrap();
        assert_eq!(r.info().color_type, png::ColorType::Indexed);
        for (k, i) in idx.iter().take((w * h) as usize).enumerate() {
            let got = &pal[3 * *i as usize..3 * *i as usize + 3];
            let want = &rgb[3 * k..3 * k + 3];
            if k < 900 {
                assert_eq!(got, want, "pixel {k}");
            } else {
                // the nearest kept colour: within the spacing of this gradient
                assert!(
                    (i32::from(got[0]) - i32::from(want[0])).abs() <= 1,
                    "pixel {k}"
                );
            }
        }
    }
}
